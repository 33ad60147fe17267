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
  double accuracy() const { return total > 0 ? static_cast<double>(correct) / total : 0.0; }
  /// The standard error of the cross-validated accuracy: the standard
  /// deviation of the inner folds' accuracies (folds without held-out nodes
  /// left out) over the square root of their number; 0 with fewer than two.
  double standard_error() const;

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
///           deficit (the folds are shared, so their common spread cancels).
enum class SelectionRule { kBest, kOneSe, kPairedSe };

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
  std::string note;
  double seconds = 0.0;

  const SelectionCandidate* best() const {
    return chosen >= 0 ? &candidates[static_cast<std::size_t>(chosen)] : nullptr;
  }
  bool operator==(const SelectionResult& o) const {
    return candidates == o.candidates && chosen == o.chosen && folds == o.folds && scheme == o.scheme &&
           solver == o.solver && note == o.note && rule == o.rule;
  }
};

}  // namespace pgm
