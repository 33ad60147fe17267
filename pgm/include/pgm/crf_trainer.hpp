#pragma once
// Minimising a training objective (training_objective.hpp) with NLopt: the
// optimiser, its stopping criteria, a progress callback and a training
// summary. The objective knows nothing about NLopt and the model
// (crf_model.hpp) knows nothing about either.

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/inference.hpp"
#include "pgm/selection_result.hpp"
#include "pgm/training_summary.hpp"
#include "pgm/training_objective.hpp"

namespace pgm {

/// Gradient-based NLopt algorithms (all local, "LD").
enum class Optimizer {
  kLbfgs,      // NLOPT_LD_LBFGS: limited-memory BFGS (default)
  kTnewton,    // NLOPT_LD_TNEWTON_PRECOND_RESTART: preconditioned truncated Newton
  kVarmetric,  // NLOPT_LD_VAR2: shifted limited-memory variable metric
  kMma,        // NLOPT_LD_MMA: method of moving asymptotes
  kCcsaq,      // NLOPT_LD_CCSAQ: conservative convex separable quadratic approximations
};

/// "lbfgs", "tnewton", "varmetric", "mma", "ccsaq".
std::string to_string(Optimizer o);
/// Throws OptionsError listing the known names.
Optimizer parse_optimizer(std::string_view name);

/// Reported after every objective evaluation the optimiser asks for.
struct TrainingProgress {
  int evaluation = 0;      // 1-based count of objective + gradient evaluations
  int iteration = 0;       // evaluations that improved on the best objective so far
  double objective = 0.0;  // J(w) at this evaluation
  double best_objective = 0.0;
  double gradient_norm = 0.0;  // Euclidean norm of dJ/dw at this evaluation
  double seconds = 0.0;        // since the start of training
};
/// Return false to stop training (the summary then says "stopped by callback").
using TrainingCallback = std::function<bool(const TrainingProgress&)>;

struct TrainerOptions {
  Optimizer algorithm = Optimizer::kLbfgs;
  /// Stop when an iteration changes the objective by less than ftol_rel times
  /// its magnitude (NLopt ftol_rel); 0 disables. >= 0.
  double ftol_rel = 1e-7;
  /// Stop when the relative change of every weight is below xtol_rel; 0 disables.
  double xtol_rel = 0.0;
  /// Maximum objective evaluations; 0 = no limit. >= 0.
  int max_evaluations = 1000;
  /// Wall-time limit in seconds; 0 = no limit. >= 0.
  double max_seconds = 0.0;
  /// Vectors kept by the limited-memory methods (L-BFGS, variable metric);
  /// 0 = NLopt's default.
  int memory = 0;
  /// Non-smooth objectives (TrainingObjective::smooth() false) are minimised
  /// by full-batch subgradient descent instead of `algorithm`: evaluation t
  /// is followed by a step of Euclidean length subgradient_step / sqrt(t)
  /// against the normalised subgradient, and the best point evaluated is
  /// returned. In weight units, > 0. ftol_rel and memory do not apply there;
  /// xtol_rel stops it once the step is below xtol_rel times |w|.
  double subgradient_step = 1.0;
  /// Called after every evaluation; may be empty.
  TrainingCallback callback;

  /// Throws OptionsError naming the bad field.
  void validate() const;
};

/// Minimises `objective` from `w` (num_parameters() entries, the start point)
/// and leaves the best weights found in `w`: with NLopt when
/// objective.smooth(), by the subgradient method of
/// TrainerOptions::subgradient_step otherwise (summary algorithm
/// "subgradient"). NLopt failures that leave no
/// usable point (invalid arguments, out of memory) throw std::runtime_error;
/// round-off stops keep the best point and are reported in the summary.
TrainingSummary minimize(const TrainingObjective& objective, std::span<double> w, const TrainerOptions& options);

/// The whole training step: learns the model's standardisation from
/// `graphs` (when `standardize`), binds the objective, minimises it
/// from the model's current weights and stores the result in the model.
/// `graphs` use the model's type indices and must all be labelled
/// (ModelError naming the first unlabelled node otherwise).
TrainingSummary train(CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                      const ObjectiveOptions& objective_options, const TrainerOptions& options,
                      bool standardize = true);

}  // namespace pgm
