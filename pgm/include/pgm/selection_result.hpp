#pragma once
// What a hyperparameter search found (model_selection.hpp): stored with a
// trained model's summary and in its model file.

#include <limits>
#include <string>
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
  double accuracy() const { return total > 0 ? static_cast<double>(correct) / total : 0.0; }

  bool operator==(const SelectionCandidate&) const = default;
};

struct SelectionResult {
  /// Every candidate scored, in search order.
  std::vector<SelectionCandidate> candidates;
  /// Index of the chosen one in `candidates`; -1 when selection was not
  /// possible (one training graph), with `note` saying why.
  int chosen = -1;
  int folds = 0;
  std::string scheme;  // "leave-one-group-out", "groups in k folds", "graphs in k folds"
  std::string solver;  // the MAP method that scored the candidates
  std::string note;
  double seconds = 0.0;

  const SelectionCandidate* best() const {
    return chosen >= 0 ? &candidates[static_cast<std::size_t>(chosen)] : nullptr;
  }
  bool operator==(const SelectionResult& o) const {
    return candidates == o.candidates && chosen == o.chosen && folds == o.folds && scheme == o.scheme &&
           solver == o.solver && note == o.note;
  }
};

}  // namespace pgm
