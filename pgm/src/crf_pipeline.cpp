#include "pgm/crf_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "pgm/crf_graph.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

bool is_strength(double v) { return std::isfinite(v) && v >= 0.0; }

// A strength given as text: "auto" is checked by the caller.
double strength_value(const std::string& text, const char* field) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !is_strength(v))
    throw OptionsError(std::string(field) + ": expected auto or a finite number >= 0, found '" + text + "'");
  return v;
}

std::string join_names(std::span<const Method> methods) {
  std::string s;
  for (Method m : methods) s += (s.empty() ? "" : ", ") + to_string(m);
  return s;
}

}  // namespace

void CrfTrainOptions::validate() const {
  check_unary_mode_choice(unary_mode);
  if (l2 && !is_strength(*l2)) throw OptionsError("l2: expected a finite number >= 0");
  if (l2_node != "auto") strength_value(l2_node, "l2_node");
  if (l2_edge != "auto") strength_value(l2_edge, "l2_edge");
  for (double v : grid_l2_node)
    if (!is_strength(v)) throw OptionsError("l2_grid_node: expected finite numbers >= 0");
  for (double v : grid_l2_edge)
    if (!is_strength(v)) throw OptionsError("l2_grid_edge: expected finite numbers >= 0");
  if (inner_folds < 2 || inner_folds > 1000) throw OptionsError("inner_folds: expected 2 to 1000");
  (void)parse_selection_rule(select_rule);
  if (!is_strength(select_default.l2_node) || !is_strength(select_default.l2_edge))
    throw OptionsError("select_default: expected finite numbers >= 0");
  (void)parse_selection_score(select_score);
  if (!select_marginals.empty() && !method_info(parse_method(select_marginals)).capabilities.marginals)
    throw OptionsError("select_marginals: " + select_marginals + " computes no marginals");
  if (max_clique_states == 0) throw OptionsError("max_clique_states: expected a positive number");
}

void check_unary_mode_choice(const std::string& text) {
  if (text == "auto") return;
  try {
    (void)parse_unary_mode(text);
  } catch (const ModelError&) {
    std::string names = "auto";
    for (std::string_view m : unary_mode_names()) (names += ", ") += m;
    throw OptionsError("unknown unary mode '" + text + "' (expected " + names + ")");
  }
}

std::vector<std::string> crf_unary_modes(const CrfTrainOptions& f) {
  if (f.unary_mode == "auto") return {"confidence_scaled", "confidence_features"};
  return {f.unary_mode};
}

CrfModel build_crf_model(const CrfSchema& schema, const CrfTrainOptions& f, const std::string& tie,
                         const std::string& bias_tie, const std::string& unary_mode) {
  const UnaryMode mode = parse_unary_mode(!unary_mode.empty() ? unary_mode : crf_unary_modes(f).front());
  std::vector<NodeType> nts = schema.node_types;
  for (NodeType& nt : nts) {
    nt.bias = f.node_bias;
    nt.unary_mode = mode;
  }
  std::vector<EdgeType> ets;
  if (!f.unary_only) ets = schema.edge_types;
  const TieKind def = parse_tie_kind(tie.empty() ? f.default_tie : tie);
  if (def == TieKind::kTranspose) throw std::invalid_argument("--ties: transpose needs a source feature; use --tie");
  const std::string bias_name = !bias_tie.empty() ? bias_tie : !tie.empty() ? tie : f.bias_tie;
  // Ties that need the same classes at both ends fall back to full where
  // an edge type joins node types of different classes.
  const auto fitting = [&](TieKind k, const EdgeType& et) {
    if (k == TieKind::kFull) return k;
    const auto& c1 = schema.node_types[static_cast<std::size_t>(et.first)].classes;
    const auto& c2 = schema.node_types[static_cast<std::size_t>(et.second)].classes;
    return c1.size() == c2.size() ? k : TieKind::kFull;
  };
  const TieKind bias_kind = bias_name.empty() ? def : parse_tie_kind(bias_name);
  if (bias_kind == TieKind::kTranspose) throw std::invalid_argument("--bias-tie: transpose is not a bias tie");
  std::vector<bool> used(f.ties.size(), false);
  for (EdgeType& et : ets) {
    et.bias = f.edge_bias;
    const int nf = et.num_effective_features();
    et.ties.assign(static_cast<std::size_t>(nf), WeightTie{fitting(def, et), -1});
    if (et.bias) et.ties.back() = WeightTie{fitting(bias_kind, et), -1};
    for (std::size_t k = 0; k < f.ties.size(); ++k) {
      const std::string& spec = f.ties[k];
      const auto eq = spec.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("--tie '" + spec + "': expected NAME=KIND");
      const std::string name = spec.substr(0, eq);
      std::string kind = spec.substr(eq + 1);
      std::string source;
      if (const auto colon = kind.find(':'); colon != std::string::npos) {
        source = kind.substr(colon + 1);
        kind = kind.substr(0, colon);
      }
      for (int g = 0; g < nf; ++g) {
        if (et.feature_name(g) != name) continue;
        WeightTie wt{parse_tie_kind(kind), -1};
        if (wt.kind == TieKind::kTranspose) {
          for (int s = 0; s < nf; ++s)
            if (et.feature_name(s) == source) wt.source = s;
          if (wt.source < 0)
            throw std::invalid_argument("--tie '" + spec + "': edge type '" + et.name + "' has no feature '" + source +
                                        "'");
        }
        et.ties[static_cast<std::size_t>(g)] = wt;
        used[k] = true;
      }
    }
  }
  for (std::size_t k = 0; k < f.ties.size(); ++k)
    if (!used[k] && !f.unary_only)
      throw std::invalid_argument("--tie '" + f.ties[k] + "': no edge type has that feature");
  return CrfModel(std::move(nts), std::move(ets));
}

bool selects_strengths(const CrfTrainOptions& f) { return !f.l2 && (f.l2_node == "auto" || f.l2_edge == "auto"); }

bool selects_unary_mode(const CrfTrainOptions& f) { return crf_unary_modes(f).size() > 1; }

ObjectiveOptions crf_objective_options(const CrfTrainOptions& f, const CrfModel& model,
                                       std::span<const LabelledCrfGraph> graphs) {
  ObjectiveOptions o;
  o.kind = parse_objective_kind(f.objective);
  o.max_clique_states = f.max_clique_states;
  o.loss_augmented_method = f.loss_augmented_method;
  o.l2_node = f.l2.value_or(f.l2_node == "auto" ? 1e-3 : strength_value(f.l2_node, "l2_node"));
  o.l2_edge = f.l2.value_or(f.l2_edge == "auto" ? 1e-3 : strength_value(f.l2_edge, "l2_edge"));
  o.num_threads = f.threads;
  if (f.class_weights == "inverse") {
    o.class_weights = inverse_frequency_class_weights(model, graphs);
  } else if (f.class_weights != "none") {
    throw std::invalid_argument("--class-weights: expected none or inverse, got '" + f.class_weights + "'");
  }
  return o;
}

TrainingCallback progress_line_printer(std::ostream& out, std::string label) {
  auto last = std::make_shared<double>(-1.0);
  return [&out, label = std::move(label), last](const TrainingProgress& p) {
    if (p.evaluation <= 3 || p.seconds - *last >= 0.2) {
      *last = p.seconds;
      std::ostringstream line;
      line << label << "eval " << std::setw(4) << p.evaluation << "  iter " << std::setw(4) << p.iteration
           << "  objective " << std::setprecision(8) << p.objective << "  |grad| " << std::setprecision(3)
           << p.gradient_norm << "  " << std::fixed << std::setprecision(2) << p.seconds << " s\n";
      out << line.str() << std::flush;
    }
    return true;
  };
}

TrainerOptions crf_trainer_options(const CrfTrainOptions& f, TrainingCallback progress) {
  TrainerOptions o;
  o.algorithm = parse_optimizer(f.algorithm);
  o.ftol_rel = f.ftol_rel;
  o.max_evaluations = f.max_evaluations;
  o.max_seconds = f.max_seconds;
  o.callback = std::move(progress);
  return o;
}

SelectedModel fit_crf(const CrfSchema& schema, const CrfTrainOptions& f, std::span<const LabelledCrfGraph> graphs,
                      TrainingCallback progress) {
  f.validate();
  const CrfModel base = build_crf_model(schema, f);
  const ObjectiveOptions po = crf_objective_options(f, base, graphs);
  if (!selects_strengths(f) && !selects_unary_mode(f)) {
    if (!f.select_ties.empty()) throw std::invalid_argument("--select-ties needs --l2-edge auto");
    SelectedModel out{base, {}, f.default_tie};
    out.training = train(out.model, graphs, po, crf_trainer_options(f, std::move(progress)), !f.no_standardize);
    return out;
  }
  // The variants: each unary mode (several with --unary-mode auto) with each
  // tie variant (several with --select-ties).
  std::vector<std::pair<std::string, std::string>> ties;  // name, spec
  if (f.select_ties.empty()) {
    ties.emplace_back(f.default_tie + (f.bias_tie.empty() ? "" : "/" + f.bias_tie), std::string());
  } else {
    for (const std::string& v : f.select_ties) ties.emplace_back(v, v);
  }
  // Without confidences in the graphs the unary modes agree, and only the
  // first is trained (unary_modes_to_compare); the names keep the mode.
  const std::vector<std::string> asked = crf_unary_modes(f);
  std::vector<UnaryMode> parsed;
  for (const std::string& mode : asked) parsed.push_back(parse_unary_mode(mode));
  std::vector<std::string> modes;
  for (UnaryMode mode : unary_modes_to_compare(parsed, graphs)) modes.push_back(to_string(mode));
  std::vector<ModelVariant> variants;
  for (const std::string& mode : modes) {
    for (const auto& [name, spec] : ties) {
      const std::string variant = asked.size() > 1 ? mode + ":" + name : name;
      if (spec.empty()) {
        variants.push_back({variant, build_crf_model(schema, f, {}, {}, mode)});
      } else {
        const auto slash = spec.find('/');
        const std::string tie = spec.substr(0, slash);
        const std::string bias = slash == std::string::npos ? std::string() : spec.substr(slash + 1);
        variants.push_back({variant, build_crf_model(schema, f, tie, bias, mode)});
      }
    }
  }
  SelectionOptions so;
  so.folds = f.inner_folds;
  so.rule = parse_selection_rule(f.select_rule);
  so.default_strengths = f.select_default;
  so.score = parse_selection_score(f.select_score);
  so.num_threads = f.threads;
  if (!f.grid_l2_node.empty()) so.grid.l2_node = f.grid_l2_node;
  if (!f.grid_l2_edge.empty()) so.grid.l2_edge = f.grid_l2_edge;
  // A strength given explicitly is a one-point grid.
  if (f.l2) {
    so.grid.l2_node = {*f.l2};
    so.grid.l2_edge = {*f.l2};
    so.grid.allow_no_edges = false;
    if (!f.select_ties.empty()) throw std::invalid_argument("--select-ties needs --l2-edge auto");
  }
  if (!f.l2 && f.l2_node != "auto") so.grid.l2_node = {strength_value(f.l2_node, "l2_node")};
  if (!f.l2 && f.l2_edge != "auto") {
    so.grid.l2_edge = {strength_value(f.l2_edge, "l2_edge")};
    so.grid.allow_no_edges = false;
    if (!f.select_ties.empty()) throw std::invalid_argument("--select-ties needs --l2-edge auto");
  }
  if (f.unary_only) so.grid.l2_edge.clear(), so.grid.allow_no_edges = true;
  const Method scoring = parse_method(f.select_by.empty() ? "icm" : f.select_by);
  const auto solver = make_map_solver(scoring);
  if (!f.select_marginals.empty())
    so.marginal_method = parse_method(f.select_marginals);
  else if (method_info(scoring).capabilities.marginals)
    so.marginal_method = scoring;
  // The selection's inner fits report no progress; the final fit does.
  const TrainerOptions to = crf_trainer_options(f, std::move(progress));
  return train_selected(variants, graphs, po, to, *solver, so, !f.no_standardize);
}

CrfTrainingSet crf_training_set(const CrfDataset& dataset, const CrfTrainOptions& options) {
  CrfTrainingSet set{build_crf_model(dataset.schema, options), {}};
  set.graphs = to_model_types(dataset, set.prototype);
  return set;
}

SelectedModel train_crf(const CrfDataset& dataset, const CrfTrainOptions& options, const std::string& what,
                        TrainingCallback progress) {
  const CrfTrainingSet set = crf_training_set(dataset, options);
  if (set.graphs.empty()) throw std::invalid_argument(what + ": the dataset has no graphs");
  return fit_crf(dataset.schema, options, set.graphs, std::move(progress));
}

std::vector<Method> parse_crf_method_list(const std::string& list) {
  std::vector<Method> out;
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    const Method m = parse_method(name);
    if (std::find(out.begin(), out.end(), m) != out.end())
      throw std::invalid_argument("--methods '" + list + "': " + name + " is listed twice");
    out.push_back(m);
  }
  if (out.empty()) throw std::invalid_argument("--methods '" + list + "': expected a comma-separated list of methods");
  return out;
}

MethodParams crf_method_params(Method m, std::span<const Method> methods, std::span<const std::string> specs) {
  MethodParams p;
  for (const std::string& s : specs) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--param '" + s + "': expected KEY=VALUE");
    std::string key = s.substr(0, eq);
    const auto colon = key.find(':');
    if (colon != std::string::npos) {
      const std::string method_name = key.substr(0, colon);
      Method target{};
      try {
        target = parse_method(method_name);
      } catch (const OptionsError& e) {
        throw std::invalid_argument("--param '" + s + "': " + e.what());
      }
      if (std::find(methods.begin(), methods.end(), target) == methods.end())
        throw std::invalid_argument("--param '" + s + "': " + method_name + " is not one of the methods run (" +
                                    join_names(methods) + ")");
      key = key.substr(colon + 1);
      if (key.empty()) throw std::invalid_argument("--param '" + s + "': expected METHOD:KEY=VALUE");
      if (target != m) continue;
    }
    p[key] = s.substr(eq + 1);
  }
  return p;
}

std::vector<NamedMapSolver> make_crf_map_solvers(std::span<const Method> methods,
                                                 std::span<const std::string> param_specs) {
  std::vector<NamedMapSolver> out;
  for (Method m : methods) {
    const MethodParams params = crf_method_params(m, methods, param_specs);
    try {
      out.push_back({to_string(m), make_map_solver(m, params)});
    } catch (const OptionsError& e) {
      if (methods.size() < 2) throw;
      throw OptionsError(std::string(e.what()) +
                         " (a --param KEY=VALUE goes to every method; METHOD:KEY=VALUE to one)");
    }
  }
  return out;
}

CrfPredictor::CrfPredictor(const CrfPredictOptions& options) {
  const Method map_method = parse_method(options.method);
  std::optional<Method> marginal_method;
  if (options.marginals.empty()) {
    if (supports_marginals(map_method)) marginal_method = map_method;
  } else if (options.marginals != "none") {
    marginal_method = parse_method(options.marginals);
  }
  std::vector<Method> methods{map_method};
  if (marginal_method && *marginal_method != map_method) methods.push_back(*marginal_method);
  map_ = make_map_solver(map_method, crf_method_params(map_method, methods, options.params));
  if (marginal_method)
    marginal_ = make_marginal_solver(*marginal_method, crf_method_params(*marginal_method, methods, options.params));
  method_name_ = to_string(map_method);
  if (marginal_method) marginals_name_ = to_string(*marginal_method);
}

std::vector<CrfGraphPrediction> CrfPredictor::predict(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                      const std::string& what) const {
  std::vector<CrfGraphPrediction> pred(graphs.size());
  // One workspace per solver for the whole run: a solver that keeps buffers
  // (MapSolver::solve_map_reusing) reuses them from graph to graph.
  WorkspaceSlot map_workspace;
  WorkspaceSlot marginal_workspace;
  for (std::size_t g = 0; g < graphs.size(); ++g) {
    try {
      validate(model, graphs[g], UnlabelledNodes::kAccept);
    } catch (const ModelError& e) {
      throw ModelError(what + ": graph " + std::to_string(g) + " (group '" + graphs[g].group + "'): " + e.what());
    }
    const FactorGraph fg = instantiate(model, graphs[g].graph);
    MapResult map = map_->solve_map_reusing(fg, map_workspace);
    pred[g].energy = fg.energy(map.assignment);
    pred[g].labels = std::move(map.assignment);
    pred[g].labels.resize(graphs[g].graph.nodes.size());
    if (marginal_) {
      MarginalResult mar = marginal_->solve_marginals_reusing(fg, marginal_workspace);
      mar.variable_beliefs.resize(graphs[g].graph.nodes.size());
      pred[g].marginals = std::move(mar.variable_beliefs);
    }
  }
  return pred;
}

CrfPrediction CrfPredictor::predict(const CrfModel& model, const CrfDataset& dataset, const std::string& what) const {
  CrfPrediction out;
  out.method = method_name_;
  out.marginals_method = marginals_name_;
  out.graphs = to_model_types(dataset, model, &out.dropped_edges);
  out.predictions = predict(model, out.graphs, what);
  return out;
}

CrfCrossvalResult crossval_crf(const CrfDataset& dataset, const CrfTrainOptions& options,
                               std::span<const NamedMapSolver> solvers, const std::string& what, int folds,
                               const CrfCrossvalHooks& hooks) {
  if (solvers.empty()) throw std::invalid_argument("crossval: no methods to score");
  if (folds < 0 || folds == 1) throw OptionsError("folds: expected 0 (leave one group out) or at least 2");
  options.validate();
  CrfTrainOptions f = options;
  // The selection scores candidates with the first method the folds are
  // scored by, unless told otherwise.
  if (f.select_by.empty()) f.select_by = solvers.front().name;

  const CrfTrainingSet set = crf_training_set(dataset, f);
  const std::vector<LabelledCrfGraph>& graphs = set.graphs;
  require_labelled(graphs, what);
  CrfCrossvalResult result;
  std::vector<Fold> fold_list;
  if (folds == 0) {
    fold_list = leave_one_group_out(graphs);
    result.plan.scheme = "leave-one-group-out";
  } else {
    fold_list = inner_folds(graphs, folds, &result.plan.scheme);
  }
  if (fold_list.size() < 2)
    throw std::invalid_argument(what + ": cross-validation needs at least two groups, found " +
                                std::to_string(fold_list.size()));
  result.plan.graphs = graphs.size();
  result.plan.folds = fold_list.size();
  result.plan.weights = set.prototype.num_parameters();
  if (hooks.on_start) hooks.on_start(result.plan);

  result.total.resize(solvers.size());
  double train_seconds = 0.0;
  int fold_no = 0;
  for (const Fold& fold : fold_list) {
    ++fold_no;
    std::vector<LabelledCrfGraph> train;
    std::vector<LabelledCrfGraph> test;
    for (int g : fold.train) train.push_back(graphs[static_cast<std::size_t>(g)]);
    for (int g : fold.test) test.push_back(graphs[static_cast<std::size_t>(g)]);
    TrainingCallback progress = hooks.progress ? hooks.progress(fold_no, fold_list.size()) : TrainingCallback{};
    const Stopwatch watch;
    // The selection of this fold sees only its training graphs.
    SelectedModel fitted = fit_crf(dataset.schema, f, train, std::move(progress));
    CrfFoldOutcome outcome;
    outcome.train_seconds = watch.seconds();
    train_seconds += outcome.train_seconds;
    outcome.number = fold_no;
    outcome.fold = fold;
    outcome.scores = evaluate_methods(fitted.model, test, solvers);
    outcome.training = std::move(fitted.training);
    outcome.variant = std::move(fitted.variant);
    for (std::size_t m = 0; m < outcome.scores.size(); ++m) result.total[m].merge(outcome.scores[m]);
    if (hooks.on_fold) hooks.on_fold(outcome);
    result.folds.push_back(std::move(outcome));
  }
  for (MethodScores& s : result.total) s.finish();
  result.mean_train_seconds = train_seconds / static_cast<double>(fold_list.size());
  return result;
}

}  // namespace pgm
