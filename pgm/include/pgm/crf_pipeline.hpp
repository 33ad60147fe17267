#pragma once
// The CRF pipeline behind `pgm train`, `pgm predict` and `pgm crossval` (and
// the Python module's pgm.train, CrfModel.predict and pgm.crossval): how a
// model is built from a dataset's schema (unary mode, biases, weight ties),
// how its L2 strengths are chosen (given, or by inner cross-validation:
// "auto"), how it is trained, how a dataset is predicted, and
// leave-one-group-out cross-validation of the whole. Options are plain typed
// structs whose member initialisers are the defaults of the programs.
// Specified in docs/pgm/training.md ("Programs") and docs/pgm/cli.md.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/crf_trainer.hpp"
#include "pgm/evaluation.hpp"
#include "pgm/inference.hpp"
#include "pgm/methods.hpp"
#include "pgm/model_selection.hpp"
#include "pgm/training_objective.hpp"

namespace pgm {

/// The unary mode `pgm train` / `crossval` and `anchoring train` /
/// `evaluate` share by default: confidence_scaled or confidence_features,
/// chosen by inner cross-validation (docs/pgm/training.md, "Learning
/// defaults of the two programs").
inline constexpr const char* kDefaultUnaryMode = "auto";

/// The L2 strengths `pgm train` / `crossval` and `anchoring train` /
/// `evaluate` share by default (--l2-node, --l2-edge): chosen by inner
/// cross-validation over the grid, with the `best` rule (docs/pgm/training.md,
/// "Learning defaults of the two programs").
inline constexpr const char* kDefaultL2Strength = "auto";

/// How a CRF is built and trained; the fields are the flags of `pgm train`
/// and `pgm crossval` (--unary-mode is unary_mode, --ties default_tie,
/// --tie ties, --l2-grid-node grid_l2_node, ...).
struct CrfTrainOptions {
  /// linear, confidence_scaled, confidence_prior, confidence_features, or
  /// auto: confidence_scaled or confidence_features, chosen by inner
  /// cross-validation with the strengths.
  std::string unary_mode = kDefaultUnaryMode;
  // Defaults from the study on shelf datasets of seeds 1 and 2
  // (docs/pgm/training.md, "Parameter sharing"): a class prior, a symmetric
  // class co-occurrence matrix, and one Potts weight per edge feature.
  bool node_bias = true;
  bool edge_bias = true;
  /// Tie of every edge feature (potts, full, symmetric, diagonal); edge types
  /// whose ends have different numbers of classes get full.
  std::string default_tie = "potts";
  /// Tie of the edge bias.
  std::string bias_tie = "symmetric";
  /// Ties of single features: NAME=KIND or NAME=transpose:SOURCE.
  std::vector<std::string> ties;
  bool no_standardize = false;
  /// Drops every edge: local features only.
  bool unary_only = false;
  /// Both strengths at once (no selection); when empty, l2_node and l2_edge apply.
  std::optional<double> l2;
  /// A number, or "auto" (chosen by inner cross-validation over a grid).
  std::string l2_node = kDefaultL2Strength;
  std::string l2_edge = kDefaultL2Strength;
  /// Edge tie variants the selection chooses among, KIND or KIND/BIASKIND;
  /// needs l2_edge "auto".
  std::vector<std::string> select_ties;
  /// Inner cross-validation folds of the selection, at most; 2..1000.
  int inner_folds = 5;
  /// MAP method scoring the selection's candidates; empty: icm for
  /// training, the first method scored for cross-validation.
  std::string select_by;
  /// How the selection picks among its candidates: "best", "one-se" or
  /// "paired-se" (SelectionRule).
  std::string select_rule = to_string(SelectionOptions{}.rule);
  /// The strengths "prefer-default" keeps unless the inner folds clearly
  /// prefer others (node, edge); each must be in its grid.
  DefaultStrengths select_default = SelectionOptions{}.default_strengths;
  /// What the selection scores the candidates by: "accuracy" or "log-loss"
  /// (SelectionScore).
  std::string select_score = to_string(SelectionOptions{}.score);
  /// The marginal method of the log-loss; empty: the scoring method when it
  /// computes marginals, else lbp.
  std::string select_marginals;
  /// Grids of the selection; empty: the library's (HyperparameterGrid).
  std::vector<double> grid_l2_node;
  std::vector<double> grid_l2_edge;
  /// pseudo-likelihood, likelihood, bethe, trw or max-margin.
  std::string objective = "pseudo-likelihood";
  std::uint64_t max_clique_states = ObjectiveOptions{}.max_clique_states;
  std::string loss_augmented_method = ObjectiveOptions{}.loss_augmented_method;
  /// none, or inverse (inverse class frequency).
  std::string class_weights = "none";
  /// NLopt algorithm: lbfgs, tnewton, varmetric, mma, ccsaq.
  std::string algorithm = "lbfgs";
  double ftol_rel = 1e-7;
  int max_evaluations = 1000;
  double max_seconds = 0.0;
  /// Threads of the objective and of the selection's folds; 0: all cores.
  int threads = 0;

  /// Throws OptionsError for a value the flags' checks refuse (a negative or
  /// non-finite strength, inner_folds outside 2..1000, max_clique_states 0).
  /// Names, kinds and ties are checked where they are used.
  void validate() const;
};

/// Checks a unary mode choice: "auto" or a UnaryMode name; throws
/// OptionsError listing the choices otherwise.
void check_unary_mode_choice(const std::string& text);

/// The unary modes options.unary_mode stands for: itself, or for "auto" the
/// candidates of the selection (confidence_scaled, confidence_features).
std::vector<std::string> crf_unary_modes(const CrfTrainOptions& options);

/// The model the options build for a dataset's schema (zero weights), with
/// `tie` / `bias_tie` / `unary_mode` in place of default_tie / bias_tie /
/// the options' (first) unary mode when not empty. Throws
/// std::invalid_argument for a bad tie spec, ModelError for a bad name.
CrfModel build_crf_model(const CrfSchema& schema, const CrfTrainOptions& options, const std::string& tie = {},
                         const std::string& bias_tie = {}, const std::string& unary_mode = {});

/// Whether the options ask for strengths chosen by inner cross-validation.
bool selects_strengths(const CrfTrainOptions& options);

/// Whether the options ask for the unary mode chosen by inner
/// cross-validation (unary_mode "auto").
bool selects_unary_mode(const CrfTrainOptions& options);

/// The objective options (kind, strengths, class weights, threads) for
/// `graphs` of `model`. With "auto", the strengths here are only the
/// fallback when selection is impossible (1e-3).
ObjectiveOptions crf_objective_options(const CrfTrainOptions& options, const CrfModel& model,
                                       std::span<const LabelledCrfGraph> graphs);

/// A training progress callback that writes one line per evaluation to
/// `out`, prefixed by `label`: the first three evaluations, then about five
/// lines a second (what `pgm train` and pgm.train print).
TrainingCallback progress_line_printer(std::ostream& out, std::string label);

/// The optimiser options, with `progress` as the callback.
TrainerOptions crf_trainer_options(const CrfTrainOptions& options, TrainingCallback progress = {});

/// Trains a model for `graphs` (in the types of build_crf_model(schema,
/// options)): with the given strengths, or with strengths (and tie variant)
/// chosen by inner cross-validation inside `graphs`. `progress` is called
/// during the final fit (and during a fit with given strengths).
SelectedModel fit_crf(const CrfSchema& schema, const CrfTrainOptions& options, std::span<const LabelledCrfGraph> graphs,
                      TrainingCallback progress = {});

/// A dataset's graphs in the types of the model the options build, and that
/// model.
struct CrfTrainingSet {
  CrfModel prototype;
  std::vector<LabelledCrfGraph> graphs;
};
CrfTrainingSet crf_training_set(const CrfDataset& dataset, const CrfTrainOptions& options);

/// crf_training_set, then fit_crf on all its graphs. Throws
/// std::invalid_argument "WHAT: the dataset has no graphs" for an empty
/// dataset; `what` names the dataset.
SelectedModel train_crf(const CrfDataset& dataset, const CrfTrainOptions& options, const std::string& what,
                        TrainingCallback progress = {});

/// Methods of a comma-separated list ("icm,junction-tree"), in order. Throws
/// OptionsError for an unknown name, std::invalid_argument for an empty list
/// or a name given twice.
std::vector<Method> parse_crf_method_list(const std::string& list);

/// The parameters method `m` gets from `--param` specs: "KEY=VALUE" goes to
/// every method, "METHOD:KEY=VALUE" to METHOD only. Throws
/// std::invalid_argument for a spec without KEY=VALUE, or one naming a
/// method that is unknown or not in `methods`.
MethodParams crf_method_params(Method m, std::span<const Method> methods, std::span<const std::string> specs);

/// One MAP solver per method, named by to_string, with the parameters of
/// crf_method_params. Throws OptionsError for a method without MAP or a
/// parameter it does not know.
std::vector<NamedMapSolver> make_crf_map_solvers(std::span<const Method> methods,
                                                 std::span<const std::string> param_specs);

/// How `pgm predict` labels a dataset.
struct CrfPredictOptions {
  /// MAP method giving each node's class.
  std::string method = "icm";
  /// Marginal method, "none", or empty: `method` when it computes marginals,
  /// else none.
  std::string marginals;
  /// Method parameters, KEY=VALUE (both methods) or METHOD:KEY=VALUE.
  std::vector<std::string> params;
};

/// The prediction of one graph.
struct CrfGraphPrediction {
  /// The MAP class of each node (an index into its node type's classes).
  Assignment labels;
  /// FactorGraph::energy of `labels` (minus their log-score).
  double energy = 0.0;
  /// One marginal per node (its node type's classes) when a marginal method
  /// ran; else empty.
  std::vector<Eigen::ArrayXd> marginals;
};

/// The prediction of a dataset.
struct CrfPrediction {
  std::string method;
  std::string marginals_method;  // empty without marginals
  /// The dataset's graphs in the model's types.
  std::vector<LabelledCrfGraph> graphs;
  /// Edges of types the model does not have, dropped.
  std::size_t dropped_edges = 0;
  std::vector<CrfGraphPrediction> predictions;
};

/// The configured solvers of CrfPredictOptions.
class CrfPredictor {
 public:
  /// Parses the methods and parameters and makes the solvers; throws
  /// OptionsError / std::invalid_argument as the flags' checks do.
  explicit CrfPredictor(const CrfPredictOptions& options);

  const std::string& method() const { return method_name_; }
  /// Empty without marginals.
  const std::string& marginals_method() const { return marginals_name_; }

  /// Predicts `graphs` (the model's types; labels may be kUnlabelled).
  /// Throws ModelError "WHAT: graph G (group 'NAME'): ..." for a graph that
  /// does not fit the model. Each solver keeps one workspace across the
  /// graphs of a call (MapSolver::solve_map_reusing,
  /// MarginalSolver::solve_marginals_reusing): the predictions are those of
  /// solves without one. A predictor may predict on several threads at once.
  std::vector<CrfGraphPrediction> predict(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                          const std::string& what) const;
  /// to_model_types, then the above.
  CrfPrediction predict(const CrfModel& model, const CrfDataset& dataset, const std::string& what) const;

 private:
  std::string method_name_;
  std::string marginals_name_;
  std::shared_ptr<const MapSolver> map_;
  std::shared_ptr<const MarginalSolver> marginal_;
};

/// One fold of crossval_crf.
struct CrfFoldOutcome {
  int number = 0;  // 1-based
  Fold fold;
  TrainingSummary training;
  std::string variant;
  double train_seconds = 0.0;        // wall time of fit_crf
  std::vector<MethodScores> scores;  // one per solver, finished
};

/// What crossval_crf knows before the first fold.
struct CrfCrossvalPlan {
  std::size_t graphs = 0;
  std::size_t folds = 0;
  int weights = 0;  // of the prototype model
  std::string scheme;
};

struct CrfCrossvalResult {
  CrfCrossvalPlan plan;
  std::vector<CrfFoldOutcome> folds;
  /// Per solver, summed over the folds, finished.
  std::vector<MethodScores> total;
  double mean_train_seconds = 0.0;
};

/// Called by crossval_crf; each may be empty.
struct CrfCrossvalHooks {
  std::function<void(const CrfCrossvalPlan&)> on_start;
  /// The training progress callback of fold `number` of `folds`.
  std::function<TrainingCallback(int number, std::size_t folds)> progress;
  std::function<void(const CrfFoldOutcome&)> on_fold;
};

/// Cross-validation of training (fit_crf, its selection inside each fold's
/// training graphs) and MAP inference by every solver. `folds` 0 is
/// leave-one-group-out (the paper's leave-one-scene-out); k >= 2 deals the
/// groups round-robin into k folds (leave-one-group-out when there are at
/// most k groups; graphs round-robin when there is one group). Throws
/// std::invalid_argument "WHAT: cross-validation needs at least two groups,
/// found N" when there are fewer than two folds, ModelError for an
/// unlabelled node. An empty options.select_by becomes the first solver's
/// name.
CrfCrossvalResult crossval_crf(const CrfDataset& dataset, const CrfTrainOptions& options,
                               std::span<const NamedMapSolver> solvers, const std::string& what, int folds = 0,
                               const CrfCrossvalHooks& hooks = {});

}  // namespace pgm
