#pragma once
// Choosing a CRF's regularisation strengths (and, optionally, among model
// variants such as edge tie kinds) by cross-validation inside the training
// data, so that no choice ever looks at the data a model is tested on.
//
// The search is coordinate-wise over a grid (docs/pgm/training.md,
// "Hyperparameter selection"):
//   1. l2_node is chosen with every edge removed (the local model), over
//      grid.l2_node, once for each group of variants with the same node
//      types (variants that differ only in their edges share it; another
//      unary mode is another group);
//   2. with its group's l2_node, for each variant, l2_edge is chosen over
//      grid.l2_edge, plus "no edges" (the local models of step 1, which are
//      the limit l2_edge -> infinity).
// A candidate's score is the MAP accuracy, pooled over the inner folds' held-
// out nodes, with the solver the caller gives. Each step picks by the
// options' SelectionRule: the best score (ties to the stronger
// regularisation), or the strongest regularisation within one standard error
// of the best. "No edges" counts as the strongest, so a dataset whose context
// does not help in the inner folds gets the local model.
//
// Inner folds: leave-one-group-out when the graphs have 2..folds groups;
// groups dealt round-robin (in order of first appearance) into `folds` folds
// when there are more; graphs dealt round-robin into min(folds, graphs)
// folds when there is one group. The folds run on `num_threads` threads;
// the result does not depend on the thread count.

#include <span>
#include <string>
#include <vector>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/crf_trainer.hpp"
#include "pgm/evaluation.hpp"
#include "pgm/inference.hpp"
#include "pgm/methods.hpp"
#include "pgm/selection_result.hpp"
#include "pgm/training_objective.hpp"

namespace pgm {

struct HyperparameterGrid {
  std::vector<double> l2_node = {1e-3, 1e-2, 1e-1, 1.0};
  std::vector<double> l2_edge = {1e-3, 1e-2, 1e-1, 1.0, 10.0};
  /// Whether "no edges" competes in step 2.
  bool allow_no_edges = true;
};

/// A model structure to choose among (e.g. one per edge tie kind): a name
/// and a model with the dataset's types (weights are ignored).
struct ModelVariant {
  std::string name;
  CrfModel prototype;
};

struct SelectionOptions {
  HyperparameterGrid grid;
  /// Inner folds at most, >= 2.
  int folds = 5;
  /// Threads running inner folds; 0 = std::thread::hardware_concurrency().
  int num_threads = 0;
  /// Relative objective tolerance of the inner fits (the trainer's own when
  /// that is looser): a candidate's score needs its model's predictions, not
  /// the last digits of its weights. > 0.
  double ftol_rel = 1e-5;
  /// An inner fold trains on at most this many graphs, taken evenly from its
  /// training graphs (0: all). Bounds the cost on datasets of many similar
  /// graphs, such as consecutive frames of a recording.
  int max_graphs = 0;
  /// How each step picks among its scored candidates.
  SelectionRule rule = SelectionRule::kBest;
  /// The strengths of SelectionRule::kPreferDefault; each must be in its
  /// grid for the rule to keep it.
  DefaultStrengths default_strengths;
  /// What the candidates are scored by.
  SelectionScore score = SelectionScore::kAccuracy;
  /// The marginal method of SelectionScore::kLogLoss (it must compute
  /// marginals); its default options.
  Method marginal_method = Method::kLoopyBp;

  /// Throws OptionsError naming the bad field.
  void validate() const;
};

/// The inner folds of `graphs` as described above (`scheme` receives their
/// kind). Empty when there is only one graph.
std::vector<Fold> inner_folds(std::span<const LabelledCrfGraph> graphs, int max_folds, std::string* scheme = nullptr);

/// The candidate `rule` picks among `candidates` (scored by `score`; the
/// text below says accuracy for SelectionCandidate::score): an index into
/// it, -1 when it is empty. A candidate regularises more than another with a
/// larger l2_edge (kNoEdges the largest), then a larger l2_node; under
/// kOneSe, the one that regularises most among those whose accuracy is at
/// least the best's minus the best's standard_error(); under kPairedSe, among
/// those whose fold-by-fold deficit against the best has a mean of at most
/// its standard error (without two folds of counts: an equal score). Ties
/// go to the higher accuracy, then to the earlier candidate. Under
/// kPreferDefault: the best unless the candidates at the default strengths
/// (when every candidate is a local model, those with defaults.l2_node;
/// else those with defaults.l2_edge) have one within the best's standard
/// error, and then the best of those; the best when none is at the default.
int choose_candidate(std::span<const SelectionCandidate> candidates, SelectionRule rule,
                     SelectionScore score = SelectionScore::kAccuracy, const DefaultStrengths& defaults = {});

/// Runs the search. `graphs` use the variants' type indices (every variant
/// has the same node and edge types, in the same order); `objective` gives
/// the objective kind, class weights and threads (its L2 strengths are
/// replaced by the candidates'); `trainer` the optimiser (its callback is
/// not called). `standardize` as in train().
SelectionResult select_hyperparameters(std::span<const ModelVariant> variants, std::span<const LabelledCrfGraph> graphs,
                                       const ObjectiveOptions& objective, const TrainerOptions& trainer,
                                       const MapSolver& solver, const SelectionOptions& options,
                                       bool standardize = true);

/// The unary modes a choice among `modes` has to compare on `graphs`: all
/// of them, or only the first when no node of the graphs carries a
/// confidence vector. Without confidences every unary mode scores w_l . f
/// (confidence_features' log-confidence features are all zero, and their
/// weights stay at zero), so the modes train the same scores and tie on
/// every candidate, where the first one is picked.
std::vector<UnaryMode> unary_modes_to_compare(std::span<const UnaryMode> modes,
                                              std::span<const LabelledCrfGraph> graphs);

/// A trained model with how it was chosen.
struct SelectedModel {
  CrfModel model;
  TrainingSummary training;
  std::string variant;
};

/// select_hyperparameters, then training of the chosen variant with the
/// chosen strengths on all of `graphs` (without edges when the choice is
/// "no edges": the model keeps its edge types with zero weights). The
/// summary carries the selection. With one graph, trains the first variant
/// with `objective`'s own strengths and says so in the selection note.
SelectedModel train_selected(std::span<const ModelVariant> variants, std::span<const LabelledCrfGraph> graphs,
                             const ObjectiveOptions& objective, const TrainerOptions& trainer, const MapSolver& solver,
                             const SelectionOptions& options, bool standardize = true);

}  // namespace pgm
