#pragma once
// Scoring CRF predictions against ground truth (accuracy, per-class
// precision / recall / F1, confusion matrix) and leave-one-group-out
// cross-validation (the paper's leave-one-scene-out, Section 5.2).

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/inference.hpp"

namespace pgm {

/// Scores of one label space (one node type).
struct ClassificationReport {
  std::vector<std::string> classes;
  /// confusion(t, p): nodes of true class t predicted as p.
  Eigen::MatrixXi confusion;
  int total = 0;
  int correct = 0;
  double accuracy = 0.0;          // correct / total (0 when total == 0)
  std::vector<int> support;       // nodes per true class
  std::vector<double> precision;  // per class; 0 when the class was never predicted
  std::vector<double> recall;     // per class; 0 when the class never occurs
  std::vector<double> f1;         // harmonic mean of the two; 0 when both are 0
  double macro_f1 = 0.0;          // mean F1 over classes that occur or are predicted

  explicit ClassificationReport(std::vector<std::string> class_names = {});
  /// Counts one node.
  void add(int truth, int predicted);
  /// Adds another report's counts (same classes).
  void merge(const ClassificationReport& other);
  /// Recomputes accuracy, precision, recall and F1 from the counts.
  void finish();
};

/// One report per node type of `model`, from the ground truth of `graphs`
/// (model type indices) and one predicted assignment per graph. Nodes
/// labelled kUnlabelled are not counted.
std::vector<ClassificationReport> score_predictions(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                    std::span<const Assignment> predictions);

/// MAP assignment of every graph under `model` by `solver`.
std::vector<Assignment> predict(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                const MapSolver& solver);

/// A MAP solver with the name reports give it (e.g. to_string(Method)).
struct NamedMapSolver {
  std::string name;
  std::unique_ptr<MapSolver> solver;
};

/// The scores of one MAP method over a set of graphs. Counts and sums, so the
/// scores of several runs (the folds of a cross-validation) can be merged;
/// finish() derives the summary fields.
struct MethodScores {
  std::string method;
  /// Node type names of the model, in model order; reports[t] scores type t.
  std::vector<std::string> node_types;
  std::vector<ClassificationReport> reports;
  int graphs = 0;           // graphs solved
  double energy_sum = 0.0;  // sum over graphs of the energy (minus the log-score) of the predicted assignment
  double seconds = 0.0;     // wall time of MapSolver::solve summed over graphs (instantiation excluded)

  // Set by finish():
  int total = 0;  // labelled nodes scored, over all node types
  int correct = 0;
  double accuracy = 0.0;  // correct / total (0 when total == 0)
  /// Mean F1 over the (node type, class) pairs that occur or are predicted;
  /// with one node type, that type's macro F1.
  double macro_f1 = 0.0;
  double mean_energy = 0.0;        // energy_sum / graphs (0 without graphs)
  double seconds_per_graph = 0.0;  // seconds / graphs (0 without graphs)

  /// Adds another run's counts and sums: same method name and node types and
  /// classes, else ModelError; a default-constructed MethodScores takes the
  /// other's method and node types, so folds can be summed into one. Call
  /// finish() afterwards.
  void merge(const MethodScores& other);
  /// Finishes the reports and recomputes the summary fields.
  void finish();
};

/// Runs every solver on every graph (each graph instantiated once under
/// `model`; model type indices, labels may be kUnlabelled) and scores its MAP
/// assignments against the labels: one finished MethodScores per solver, in
/// the order given. The energy is FactorGraph::energy of the assignment, the
/// time that of solve() alone. Throws ModelError naming the graph (index and
/// group) when a graph does not fit the model (see validate).
std::vector<MethodScores> evaluate_methods(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                           std::span<const NamedMapSolver> solvers);

/// One fold: the graphs (indices into the dataset) to train and to test on.
struct Fold {
  std::string test_group;
  std::vector<int> train;
  std::vector<int> test;
};

/// One fold per distinct group (in order of first appearance): its graphs
/// are the test set, all others the training set.
std::vector<Fold> leave_one_group_out(std::span<const LabelledCrfGraph> graphs);

struct FoldResult {
  Fold fold;
  std::vector<ClassificationReport> reports;  // per node type
  double train_seconds = 0.0;
  double predict_seconds = 0.0;
};

struct CrossValidationResult {
  std::vector<FoldResult> folds;
  std::vector<ClassificationReport> total;  // counts summed over folds, per node type
};

/// Trains a model on a fold's training graphs.
using TrainFunction = std::function<CrfModel(std::span<const LabelledCrfGraph> train)>;
/// Predicts one assignment per test graph with a trained model.
using PredictFunction =
    std::function<std::vector<Assignment>(const CrfModel& model, std::span<const LabelledCrfGraph> test)>;
/// Called after each fold (for progress output); may be empty.
using FoldCallback = std::function<void(const FoldResult&)>;

/// Runs `train` and `predict` on every fold and scores the predictions.
/// Folds with an empty training or test set are skipped.
CrossValidationResult cross_validate(std::span<const LabelledCrfGraph> graphs, std::span<const Fold> folds,
                                     const TrainFunction& train, const PredictFunction& predict,
                                     const FoldCallback& on_fold = {});

}  // namespace pgm
