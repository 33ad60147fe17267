#pragma once
// From geometry to a CRF instance (Section 4.3.2): a table and the boxes of
// the objects on it become a pgm::CrfGraph with the Table 2 unary features on
// every node and the Table 3 pairwise features on an edge between every pair
// of objects within the context range. Also the conversion of annotated KTH
// desk scenes into a labelled dataset.
//
// Schema (scene_schema()): one node type "object" whose features are the
// seven Table 2 features in features::kUnaryFeatureNames order; one edge type
// "object_object" (object -> object) with the five non-constant Table 3
// features (volume_ratio, hdist_centroids, table_border_diff,
// table_center_diff, table_angle_diff). Table 3's `bias` is not a column: it
// is EdgeType::bias, a model choice (set it when building the model).
//
// Edges: for objects i < j (input order) with hdist_centroids <= context_range
// an edge (first = i, second = j); its asymmetric features are measured from
// i to j (features/pairwise_features.hpp gives the sign conventions).

#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "features/kth_scene.hpp"
#include "features/oriented_box.hpp"
#include "features/table.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/crf_graph.hpp"

namespace anchoring {

inline constexpr const char* kObjectNodeType = "object";
inline constexpr const char* kObjectEdgeType = "object_object";

struct SceneFeatureOptions {
  /// Largest horizontal distance between two objects' centroids (metres) for
  /// an edge between them (the paper's context range). 0 gives no edges.
  double context_range = 0.6;

  /// Throws std::invalid_argument naming the field unless context_range is
  /// finite and >= 0.
  void validate() const;
};

/// Node type (index 0) with these classes and the Table 2 features, edge type
/// (index 0) between two such nodes with the Table 3 features without bias.
pgm::CrfSchema scene_schema(std::vector<std::string> classes);

/// Fills `out` with the scene graph of `boxes` on `table`: node i is boxes[i]
/// (node type 0, confidence = confidences[i] if given), edges as described
/// above (edge type 0). `confidences` is empty or has one vector per box.
/// Reuses the storage of `out`: rebuilding a graph of the same size does not
/// allocate. Throws std::invalid_argument for a confidence count mismatch.
void build_scene_graph(const features::Table& table, std::span<const features::OrientedBox> boxes,
                       std::span<const Eigen::VectorXd> confidences, const SceneFeatureOptions& options,
                       pgm::CrfGraph& out);

/// As above, with the edges given instead of found: `edges` are pairs
/// (i, j) of box indices, i < j (a SceneGraph's edges), each becoming an edge
/// (first = i, second = j) in that order. Throws std::invalid_argument for a
/// confidence count mismatch or a pair out of range or not ordered.
void build_scene_graph(const features::Table& table, std::span<const features::OrientedBox> boxes,
                       std::span<const Eigen::VectorXd> confidences, std::span<const std::pair<int, int>> edges,
                       pgm::CrfGraph& out);

/// Convenience: a new graph.
pgm::CrfGraph build_scene_graph(const features::Table& table, std::span<const features::OrientedBox> boxes,
                                const SceneFeatureOptions& options = {});

/// The labelled dataset of annotated KTH scenes: one graph per scene (its
/// objects in file order, labels = their categories), group = the scene's
/// desk. The classes are the sorted set of categories over all scenes.
pgm::CrfDataset kth_dataset(std::span<const features::KthScene> scenes, const SceneFeatureOptions& options = {});

}  // namespace anchoring
