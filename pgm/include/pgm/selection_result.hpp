#pragma once
// What a hyperparameter search found (model_selection.hpp): stored with a
// trained model's summary and in its model file.

#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace pgm {

/// l2_edge of the candidate without edges.
inline constexpr double kNoEdges = std::numeric_limits<double>::infinity();

/// What a candidate is scored by on the inner folds' held-out nodes
/// (docs/pgm/training.md, "Hyperparameter selection"):
///   accuracy  the MAP accuracy (higher is better);
///   log-loss  the mean of -log b_i(y_i), b_i the node's marginal belief
///             from a marginal method, floored at kLogLossFloor (lower is
///             better): a continuous proper score, less noisy than 0/1.
enum class SelectionScore { kAccuracy, kLogLoss };

std::string to_string(SelectionScore score);
/// Throws OptionsError naming the accepted scores.
SelectionScore parse_selection_score(std::string_view name);
std::vector<std::string_view> selection_score_names();

/// The smallest belief the log-loss takes: a node given probability 0 costs
/// -log(1e-12), about 27.6, not infinity.
inline constexpr double kLogLossFloor = 1e-12;

/// One point of the search and its inner cross-validated score.
struct SelectionCandidate {
  /// ModelVariant::name; for step 1 (no edges) "" when every variant has
  /// the same node types, else the first variant of the candidate's group.
  std::string variant;
  double l2_node = 0.0;
  double l2_edge = 0.0;  // kNoEdges for the local model
  int correct = 0;       // held-out nodes right, over the inner folds
  int total = 0;
  /// correct and total of each inner fold, in fold order (they sum to
  /// correct and total); empty in model files written before they were kept.
  std::vector<int> fold_correct;
  std::vector<int> fold_total;
  /// Under SelectionScore::kLogLoss: the sum of -log b_i(y_i) over the
  /// held-out nodes, and that sum for each inner fold; 0 and empty otherwise.
  double log_loss_sum = 0.0;
  std::vector<double> fold_log_loss_sum;
  double accuracy() const { return total > 0 ? static_cast<double>(correct) / total : 0.0; }
  /// The mean log-loss per held-out node (0 without nodes).
  double log_loss() const { return total > 0 ? log_loss_sum / total : 0.0; }
  /// The score `score` compares, higher is better: the accuracy, or minus
  /// the mean log-loss.
  double score(SelectionScore score) const { return score == SelectionScore::kAccuracy ? accuracy() : -log_loss(); }
  /// The standard error of that cross-validated score: the standard deviation
  /// of the inner folds' scores (folds without held-out nodes left out) over
  /// the square root of their number; 0 with fewer than two.
  double standard_error(SelectionScore score = SelectionScore::kAccuracy) const;
  /// The score of each inner fold with held-out nodes, in fold order.
  std::vector<double> fold_scores(SelectionScore score) const;

  bool operator==(const SelectionCandidate&) const = default;
};

/// How the search picks among its scored candidates
/// (docs/pgm/training.md, "Hyperparameter selection"):
///   best    the highest pooled accuracy; ties go to the stronger
///           regularisation;
///   one-se  the strongest regularisation whose accuracy is within one
///           standard error of the best's (the "one-standard-error rule");
///   paired-se  the strongest regularisation whose mean deficit against the
///           best, fold by fold, is within one standard error of that
///           deficit (the folds are shared, so their common spread cancels);
///   prefer-default  the default strengths (SelectionOptions::
///           default_strengths), unless the best beats them by more than its
///           standard error.
enum class SelectionRule { kBest, kOneSe, kPairedSe, kPreferDefault };

/// The strengths SelectionRule::kPreferDefault keeps unless the inner folds
/// clearly prefer others.
struct DefaultStrengths {
  double l2_node = 1e-3;
  double l2_edge = 1.0;
  bool operator==(const DefaultStrengths&) const = default;
};

std::string to_string(SelectionRule rule);
/// Throws OptionsError naming the accepted rules.
SelectionRule parse_selection_rule(std::string_view name);
std::vector<std::string_view> selection_rule_names();

struct SelectionResult {
  /// Every candidate scored, in search order.
  std::vector<SelectionCandidate> candidates;
  /// Index of the chosen one in `candidates`; -1 when selection was not
  /// possible (one training graph), with `note` saying why.
  int chosen = -1;
  int folds = 0;
  std::string scheme;  // "leave-one-group-out", "groups in k folds", "graphs in k folds"
  std::string solver;  // the MAP method that scored the candidates
  SelectionRule rule = SelectionRule::kBest;
  /// The default strengths of kPreferDefault (the library's under the other
  /// rules).
  DefaultStrengths default_strengths;
  SelectionScore score = SelectionScore::kAccuracy;
  /// The marginal method of the log-loss; empty under kAccuracy.
  std::string marginal_solver;
  std::string note;
  double seconds = 0.0;

  const SelectionCandidate* best() const {
    return chosen >= 0 ? &candidates[static_cast<std::size_t>(chosen)] : nullptr;
  }
  bool operator==(const SelectionResult& o) const {
    return candidates == o.candidates && chosen == o.chosen && folds == o.folds && scheme == o.scheme &&
           solver == o.solver && note == o.note && rule == o.rule && default_strengths == o.default_strengths &&
           score == o.score && marginal_solver == o.marginal_solver;
  }
};

}  // namespace pgm
