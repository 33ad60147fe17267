#pragma once
// What a CRF training run did (objective, optimiser, stopping reason,
// strengths and how they were chosen), as model files store it. Its own
// header so that the model readers and writers need not include the trainer.

#include <optional>
#include <string>

#include "pgm/selection_result.hpp"

namespace pgm {

/// What a training run did; stored in model files.
struct TrainingSummary {
  std::string objective = "pseudo-likelihood";  // to_string(ObjectiveKind)
  std::string algorithm;                        // to_string(Optimizer)
  std::string termination;                      // e.g. "ftol_rel reached", "max_evaluations reached"
  bool success = false;  // a stopping criterion was met (NLopt: a success code); not a claim of optimality
  int iterations = 0;    // evaluations that improved the objective
  int evaluations = 0;   // objective + gradient evaluations
  double initial_objective = 0.0;
  double final_objective = 0.0;
  double gradient_norm = 0.0;  // at the returned weights
  double seconds = 0.0;        // wall time
  int num_graphs = 0;
  int num_parameters = 0;
  double l2_node = 0.0;
  double l2_edge = 0.0;
  bool class_weights = false;  // whether class weights were used
  /// How l2_node / l2_edge (and the model variant) were chosen, when they
  /// were chosen by inner cross-validation (model_selection.hpp).
  std::optional<SelectionResult> selection;

  bool operator==(const TrainingSummary&) const = default;
};

}  // namespace pgm
