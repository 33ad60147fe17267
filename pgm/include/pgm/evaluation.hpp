#pragma once
// Scoring CRF predictions against ground truth (accuracy, per-class
// precision / recall / F1, confusion matrix) and leave-one-group-out
// cross-validation (the paper's leave-one-scene-out, Section 5.2).

#include <functional>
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
  double accuracy = 0.0;           // correct / total (0 when total == 0)
  std::vector<int> support;        // nodes per true class
  std::vector<double> precision;   // per class; 0 when the class was never predicted
  std::vector<double> recall;      // per class; 0 when the class never occurs
  std::vector<double> f1;          // harmonic mean of the two; 0 when both are 0
  double macro_f1 = 0.0;           // mean F1 over classes that occur or are predicted

  explicit ClassificationReport(std::vector<std::string> class_names = {});
  /// Counts one node.
  void add(int truth, int predicted);
  /// Adds another report's counts (same classes).
  void merge(const ClassificationReport& other);
  /// Recomputes accuracy, precision, recall and F1 from the counts.
  void finish();
};

/// One report per node type of `model`, from the ground truth of `graphs`
/// (model type indices) and one predicted assignment per graph.
std::vector<ClassificationReport> score_predictions(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                    std::span<const Assignment> predictions);

/// MAP assignment of every graph under `model` by `solver`.
std::vector<Assignment> predict(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                const MapSolver& solver);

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
