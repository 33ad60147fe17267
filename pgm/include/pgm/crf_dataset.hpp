#pragma once
// Labelled scene graphs for CRF training and evaluation, and their text file
// format (specified in docs/pgm/training.md, "Dataset file format").

#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "pgm/crf_graph.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/format_error.hpp"

namespace pgm {

/// The label of a node whose class is not known (`?` in a dataset file): a
/// scene to classify rather than to learn from or to score.
inline constexpr int kUnlabelled = -1;

/// A scene graph with its ground truth.
struct LabelledCrfGraph {
  CrfGraph graph;
  /// Ground-truth class of each node, an index into the node type's classes,
  /// or kUnlabelled.
  std::vector<int> labels;
  /// The group this graph belongs to (e.g. the scene it came from);
  /// leave-one-group-out cross-validation never splits a group.
  std::string group;
};

/// What a dataset file declares before its graphs: the node and edge types
/// (names, classes, feature names, endpoint types). Bias, unary mode, ties
/// and weights are model choices and not part of a dataset.
struct CrfSchema {
  std::vector<NodeType> node_types;
  std::vector<EdgeType> edge_types;
};

struct CrfDataset {
  CrfSchema schema;
  std::vector<LabelledCrfGraph> graphs;
};

/// Whether validate() accepts nodes labelled kUnlabelled.
enum class UnlabelledNodes {
  kReject,  // every node needs a class (training)
  kAccept,  // kUnlabelled is allowed (prediction, scoring)
};

/// Throws ModelError unless `g` is a valid graph of `model` (see validate) with
/// one label per node, in range or (with UnlabelledNodes::kAccept) kUnlabelled.
void validate(const CrfModel& model, const LabelledCrfGraph& g, UnlabelledNodes unlabelled = UnlabelledNodes::kReject);

/// Number of nodes labelled kUnlabelled in `graphs`.
std::size_t count_unlabelled(std::span<const LabelledCrfGraph> graphs);

/// Throws ModelError naming the first graph (index and group) and node whose
/// label is kUnlabelled: "WHAT: graph 3 (group 'kitchen'), node 2 has no class
/// ('?'); training needs every node labelled". `what` names the data (e.g. the
/// dataset file).
void require_labelled(std::span<const LabelledCrfGraph> graphs, const std::string& what);

/// Reads a dataset file; throws FormatError naming the file and line. A node
/// class `?` reads as kUnlabelled (and is written back as `?`).
CrfDataset read_crf_dataset(const std::filesystem::path& path);
/// Parses dataset text; `source` names it in error messages.
CrfDataset parse_crf_dataset(const std::string& text, const std::string& source = "<dataset>");
/// Writes a dataset (numbers printed so that they read back exactly) through a
/// temporary file renamed into place; throws FormatError on I/O failure.
void write_crf_dataset(const std::filesystem::path& path, const CrfDataset& dataset);
std::string format_crf_dataset(const CrfDataset& dataset);

/// A copy of `graphs` without any edges (the "local features only" baseline).
std::vector<LabelledCrfGraph> drop_edges(std::span<const LabelledCrfGraph> graphs);

/// Node and edge types of `model` converted into `dataset`'s indices:
/// returns the graphs with node and edge type indices of `model`, matching
/// types by name. Throws ModelError when a node type of the dataset is
/// missing from the model or differs in classes or feature names, or an edge
/// type the model has differs in endpoints or feature names. Edges whose type
/// the model does not have are dropped; `dropped_edges` (if given) counts them.
std::vector<LabelledCrfGraph> to_model_types(const CrfDataset& dataset, const CrfModel& model,
                                             std::size_t* dropped_edges = nullptr);

/// Learns the standardisation of every node and edge type of `model` from the
/// training graphs (mean and population standard deviation per feature; a
/// feature with no spread, or never observed, gets mean 0 and scale 1 so it is
/// left unchanged) and stores it in the model.
void fit_standardization(CrfModel& model, std::span<const LabelledCrfGraph> graphs);

}  // namespace pgm
