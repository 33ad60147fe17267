#include "pgm/crf_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include <nlopt.h>

#include "pgm/enum_names.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr EnumName<Optimizer> kOptimizerNames[] = {{Optimizer::kLbfgs, "lbfgs"},
                                                   {Optimizer::kTnewton, "tnewton"},
                                                   {Optimizer::kVarmetric, "varmetric"},
                                                   {Optimizer::kMma, "mma"},
                                                   {Optimizer::kCcsaq, "ccsaq"}};

}  // namespace

std::string to_string(Optimizer o) { return std::string(name_of(kOptimizerNames, o)); }

Optimizer parse_optimizer(std::string_view name) {
  return parse_name<OptionsError>(kOptimizerNames, name, "optimiser");
}

void TrainerOptions::validate() const {
  if (!(ftol_rel >= 0.0 && std::isfinite(ftol_rel))) throw OptionsError("TrainerOptions.ftol_rel must be >= 0");
  if (!(xtol_rel >= 0.0 && std::isfinite(xtol_rel))) throw OptionsError("TrainerOptions.xtol_rel must be >= 0");
  if (max_evaluations < 0) throw OptionsError("TrainerOptions.max_evaluations must be >= 0");
  if (!(max_seconds >= 0.0 && std::isfinite(max_seconds)))
    throw OptionsError("TrainerOptions.max_seconds must be >= 0");
  if (memory < 0) throw OptionsError("TrainerOptions.memory must be >= 0");
  if (!(subgradient_step > 0.0 && std::isfinite(subgradient_step)))
    throw OptionsError("TrainerOptions.subgradient_step must be finite and > 0");
}

namespace {

nlopt_algorithm nlopt_of(Optimizer o) {
  switch (o) {
    case Optimizer::kLbfgs: return NLOPT_LD_LBFGS;
    case Optimizer::kTnewton: return NLOPT_LD_TNEWTON_PRECOND_RESTART;
    case Optimizer::kVarmetric: return NLOPT_LD_VAR2;
    case Optimizer::kMma: return NLOPT_LD_MMA;
    case Optimizer::kCcsaq: return NLOPT_LD_CCSAQ;
  }
  return NLOPT_LD_LBFGS;
}

struct Context {
  const TrainingObjective* objective;
  const TrainerOptions* options;
  Stopwatch watch;  // started with the context, before the optimiser
  nlopt_opt opt;
  int evaluations = 0;
  int iterations = 0;
  double initial = 0.0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_w;
  double best_gradient_norm = 0.0;
  bool stopped_by_callback = false;
  std::string error;
};

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  try {
    std::vector<double> local;
    std::span<double> g;
    if (grad != nullptr) {
      g = std::span<double>(grad, n);
    } else {
      local.resize(n);
      g = local;
    }
    const double value = ctx->objective->evaluate(std::span<const double>(x, n), g);
    double sq = 0.0;
    for (double v : g) sq += v * v;
    const double gnorm = std::sqrt(sq);
    ++ctx->evaluations;
    if (ctx->evaluations == 1) ctx->initial = value;
    if (value < ctx->best) {
      ctx->best = value;
      ctx->best_w.assign(x, x + n);
      ctx->best_gradient_norm = gnorm;
      ++ctx->iterations;
    }
    if (ctx->options->callback) {
      TrainingProgress p;
      p.evaluation = ctx->evaluations;
      p.iteration = ctx->iterations;
      p.objective = value;
      p.best_objective = ctx->best;
      p.gradient_norm = gnorm;
      p.seconds = ctx->watch.seconds();
      if (!ctx->options->callback(p)) {
        ctx->stopped_by_callback = true;
        nlopt_force_stop(ctx->opt);
      }
    }
    return value;
  } catch (const std::exception& e) {
    ctx->error = e.what();
    nlopt_force_stop(ctx->opt);
    return std::numeric_limits<double>::quiet_NaN();
  }
}

std::string termination_of(nlopt_result r, bool by_callback) {
  if (by_callback) return "stopped by callback";
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval reached";
    case NLOPT_FTOL_REACHED: return "ftol_rel reached";
    case NLOPT_XTOL_REACHED: return "xtol_rel reached";
    case NLOPT_MAXEVAL_REACHED: return "max_evaluations reached";
    case NLOPT_MAXTIME_REACHED: return "max_seconds reached";
    case NLOPT_FAILURE: return "failure";
    case NLOPT_INVALID_ARGS: return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited";
    case NLOPT_FORCED_STOP: return "forced stop";
    default: return "nlopt code " + std::to_string(static_cast<int>(r));
  }
}

// Full-batch subgradient descent with diminishing, normalised steps: after
// evaluation t the weights move by subgradient_step / sqrt(t) against g / |g|.
// The objective need not decrease from one step to the next, so the best point
// evaluated is kept; for a convex objective the best value tends to the
// minimum as the steps shrink (their sum diverges), at a rate of about
// 1 / sqrt(t).
TrainingSummary minimize_subgradient(const TrainingObjective& objective, std::span<double> w,
                                     const TrainerOptions& options, TrainingSummary s) {
  if (options.max_evaluations == 0 && options.max_seconds == 0.0 && options.xtol_rel == 0.0 && !options.callback)
    throw OptionsError(
        "TrainerOptions: the subgradient method (non-smooth objective) needs max_evaluations, "
        "max_seconds, xtol_rel or a callback to stop");
  const Stopwatch watch;
  auto elapsed = [&] { return watch.seconds(); };
  const std::size_t n = w.size();
  std::vector<double> x(w.begin(), w.end());
  std::vector<double> g(n);
  std::vector<double> best_w;
  double best = std::numeric_limits<double>::infinity();
  for (int t = 1;; ++t) {
    const double value = objective.evaluate(x, g);
    if (!std::isfinite(value)) throw std::runtime_error("training stopped: the objective is not finite");
    double sq = 0.0;
    for (double v : g) sq += v * v;
    const double gnorm = std::sqrt(sq);
    ++s.evaluations;
    if (s.evaluations == 1) s.initial_objective = value;
    if (value < best) {
      best = value;
      best_w = x;
      s.gradient_norm = gnorm;
      ++s.iterations;
    }
    if (options.callback) {
      TrainingProgress p;
      p.evaluation = s.evaluations;
      p.iteration = s.iterations;
      p.objective = value;
      p.best_objective = best;
      p.gradient_norm = gnorm;
      p.seconds = elapsed();
      if (!options.callback(p)) {
        s.termination = "stopped by callback";
        s.success = false;
        break;
      }
    }
    if (gnorm == 0.0) {
      s.termination = "zero subgradient";
      s.success = true;
      break;
    }
    if (options.max_evaluations > 0 && s.evaluations >= options.max_evaluations) {
      s.termination = "max_evaluations reached";
      s.success = true;
      break;
    }
    if (options.max_seconds > 0.0 && elapsed() >= options.max_seconds) {
      s.termination = "max_seconds reached";
      s.success = true;
      break;
    }
    const double step = options.subgradient_step / std::sqrt(static_cast<double>(t));
    double xsq = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      x[k] -= step * g[k] / gnorm;
      xsq += x[k] * x[k];
    }
    if (options.xtol_rel > 0.0 && step < options.xtol_rel * std::sqrt(xsq)) {
      s.termination = "xtol_rel reached";
      s.success = true;
      break;
    }
  }
  std::copy(best_w.begin(), best_w.end(), w.begin());
  s.final_objective = best;
  s.seconds = elapsed();
  return s;
}

}  // namespace

TrainingSummary minimize(const TrainingObjective& objective, std::span<double> w, const TrainerOptions& options) {
  options.validate();
  const unsigned n = static_cast<unsigned>(objective.num_parameters());
  if (w.size() != n)
    throw ModelError("minimize: " + std::to_string(n) + " start weights expected, got " + std::to_string(w.size()));
  TrainingSummary s;
  s.algorithm = to_string(options.algorithm);
  s.num_graphs = objective.num_graphs();
  s.num_parameters = static_cast<int>(n);

  Context ctx;
  ctx.objective = &objective;
  ctx.options = &options;

  if (n == 0) {
    s.success = true;
    s.termination = "no weights to train";
    s.initial_objective = s.final_objective = objective.evaluate(std::span<const double>{}, {});
    return s;
  }
  if (!objective.smooth()) {
    s.algorithm = "subgradient";
    return minimize_subgradient(objective, w, options, s);
  }

  nlopt_opt opt = nlopt_create(nlopt_of(options.algorithm), n);
  if (opt == nullptr) throw std::runtime_error("NLopt: cannot create the optimiser");
  ctx.opt = opt;
  nlopt_set_min_objective(opt, &nlopt_objective, &ctx);
  nlopt_set_ftol_rel(opt, options.ftol_rel);
  nlopt_set_xtol_rel(opt, options.xtol_rel);
  if (options.max_evaluations > 0) nlopt_set_maxeval(opt, options.max_evaluations);
  if (options.max_seconds > 0.0) nlopt_set_maxtime(opt, options.max_seconds);
  if (options.memory > 0) nlopt_set_vector_storage(opt, static_cast<unsigned>(options.memory));

  std::vector<double> x(w.begin(), w.end());
  double fmin = 0.0;
  const nlopt_result r = nlopt_optimize(opt, x.data(), &fmin);
  nlopt_destroy(opt);
  s.seconds = ctx.watch.seconds();
  if (!ctx.error.empty()) throw std::runtime_error("training stopped: " + ctx.error);
  if (ctx.best_w.empty()) throw std::runtime_error("NLopt: " + termination_of(r, false) + " before any evaluation");

  // The best evaluated point (NLopt's returned x can be a rejected trial
  // point after a forced or round-off stop).
  std::copy(ctx.best_w.begin(), ctx.best_w.end(), w.begin());
  s.success = r > 0;
  s.termination = termination_of(r, ctx.stopped_by_callback);
  s.iterations = ctx.iterations;
  s.evaluations = ctx.evaluations;
  s.initial_objective = ctx.initial;
  s.final_objective = ctx.best;
  s.gradient_norm = ctx.best_gradient_norm;
  return s;
}

TrainingSummary train(CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                      const ObjectiveOptions& objective_options, const TrainerOptions& options, bool standardize) {
  options.validate();
  require_labelled(graphs, "training");
  if (standardize) fit_standardization(model, graphs);
  const std::unique_ptr<TrainingObjective> objective = make_objective(model, graphs, objective_options);
  std::vector<double> w(model.parameters().begin(), model.parameters().end());
  TrainingSummary s = minimize(*objective, w, options);
  s.objective = to_string(objective_options.kind);
  s.l2_node = objective_options.l2_node;
  s.l2_edge = objective_options.l2_edge;
  s.class_weights = !objective_options.class_weights.empty();
  model.set_parameters(w);
  return s;
}

}  // namespace pgm
