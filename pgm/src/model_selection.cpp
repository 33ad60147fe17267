#include "pgm/model_selection.hpp"

#include <algorithm>
#include <cstdio>
#include <atomic>
#include <memory>
#include <optional>
#include <cmath>
#include <exception>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "pgm/crf_graph.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr EnumName<SelectionRule> kSelectionRuleNames[] = {
    {SelectionRule::kBest, "best"},
    {SelectionRule::kOneSe, "one-se"},
    {SelectionRule::kPairedSe, "paired-se"},
    {SelectionRule::kPreferDefault, "prefer-default"},
};

constexpr EnumName<SelectionScore> kSelectionScoreNames[] = {
    {SelectionScore::kAccuracy, "accuracy"},
    {SelectionScore::kLogLoss, "log-loss"},
};

// The score of fold f, higher is better; nothing for a fold without
// held-out nodes or without counts.
std::optional<double> fold_score(const SelectionCandidate& c, std::size_t f, SelectionScore score) {
  if (f >= c.fold_total.size() || f >= c.fold_correct.size() || c.fold_total[f] <= 0) return std::nullopt;
  if (score == SelectionScore::kAccuracy) return static_cast<double>(c.fold_correct[f]) / c.fold_total[f];
  if (f >= c.fold_log_loss_sum.size()) return std::nullopt;
  return -c.fold_log_loss_sum[f] / c.fold_total[f];
}

// The mean of `x` and its standard error (sample standard deviation over
// the square root of the count; 0 with fewer than two values).
struct MeanSe {
  double mean = 0.0;
  double se = 0.0;
};
MeanSe mean_se(const std::vector<double>& x) {
  MeanSe out;
  if (x.empty()) return out;
  for (double v : x) out.mean += v;
  out.mean /= static_cast<double>(x.size());
  if (x.size() < 2) return out;
  double ss = 0.0;
  for (double v : x) ss += (v - out.mean) * (v - out.mean);
  out.se = std::sqrt(ss / static_cast<double>(x.size() - 1)) / std::sqrt(static_cast<double>(x.size()));
  return out;
}

}  // namespace

std::string to_string(SelectionRule rule) { return std::string(name_of(kSelectionRuleNames, rule)); }

SelectionRule parse_selection_rule(std::string_view name) {
  return parse_name<OptionsError>(kSelectionRuleNames, name, "selection rule");
}

std::vector<std::string_view> selection_rule_names() { return names_of(kSelectionRuleNames); }

std::string to_string(SelectionScore score) { return std::string(name_of(kSelectionScoreNames, score)); }

SelectionScore parse_selection_score(std::string_view name) {
  return parse_name<OptionsError>(kSelectionScoreNames, name, "selection score");
}

std::vector<std::string_view> selection_score_names() { return names_of(kSelectionScoreNames); }

std::vector<double> SelectionCandidate::fold_scores(SelectionScore score) const {
  std::vector<double> out;
  for (std::size_t f = 0; f < fold_total.size(); ++f)
    if (const auto s = fold_score(*this, f, score)) out.push_back(*s);
  return out;
}

double SelectionCandidate::standard_error(SelectionScore score) const { return mean_se(fold_scores(score)).se; }

void SelectionOptions::validate() const {
  if (folds < 2) throw OptionsError("SelectionOptions.folds must be >= 2");
  if (num_threads < 0) throw OptionsError("SelectionOptions.num_threads must be >= 0");
  if (!(ftol_rel > 0.0 && std::isfinite(ftol_rel)))
    throw OptionsError("SelectionOptions.ftol_rel must be finite and > 0");
  if (max_graphs < 0) throw OptionsError("SelectionOptions.max_graphs must be >= 0");
  if (!(default_strengths.l2_node >= 0.0 && std::isfinite(default_strengths.l2_node) &&
        default_strengths.l2_edge >= 0.0 && std::isfinite(default_strengths.l2_edge)))
    throw OptionsError("SelectionOptions.default_strengths must be finite and >= 0");
  if (score == SelectionScore::kLogLoss && !method_info(marginal_method).capabilities.marginals)
    throw OptionsError("SelectionOptions.marginal_method: " + to_string(marginal_method) +
                       " computes no marginals for the log-loss");
  if (grid.l2_node.empty()) throw OptionsError("SelectionOptions.grid.l2_node must not be empty");
  if (grid.l2_edge.empty() && !grid.allow_no_edges)
    throw OptionsError("SelectionOptions.grid.l2_edge must not be empty");
  for (double v : grid.l2_node)
    if (!(v >= 0.0 && std::isfinite(v)))
      throw OptionsError("SelectionOptions.grid.l2_node values must be finite and >= 0");
  for (double v : grid.l2_edge)
    if (!(v >= 0.0 && std::isfinite(v)))
      throw OptionsError("SelectionOptions.grid.l2_edge values must be finite and >= 0");
}

std::vector<Fold> inner_folds(std::span<const LabelledCrfGraph> graphs, int max_folds, std::string* scheme) {
  std::vector<Fold> folds;
  if (graphs.size() < 2 || max_folds < 2) return folds;
  std::unordered_map<std::string, int> index;
  std::vector<int> group_of(graphs.size());
  for (std::size_t g = 0; g < graphs.size(); ++g) {
    auto [it, inserted] = index.try_emplace(graphs[g].group, static_cast<int>(index.size()));
    group_of[g] = it->second;
  }
  const int groups = static_cast<int>(index.size());
  std::vector<int> fold_of(graphs.size());
  int k = 0;
  std::string kind;
  if (groups >= 2) {
    k = std::min(groups, max_folds);
    kind = groups <= max_folds ? "leave-one-group-out" : "groups in " + std::to_string(k) + " folds";
    for (std::size_t g = 0; g < graphs.size(); ++g) fold_of[g] = group_of[g] % k;
  } else {
    k = std::min(static_cast<int>(graphs.size()), max_folds);
    kind = "graphs in " + std::to_string(k) + " folds";
    for (std::size_t g = 0; g < graphs.size(); ++g) fold_of[g] = static_cast<int>(g) % k;
  }
  folds.resize(static_cast<std::size_t>(k));
  for (int f = 0; f < k; ++f) folds[static_cast<std::size_t>(f)].test_group = "inner fold " + std::to_string(f + 1);
  for (std::size_t g = 0; g < graphs.size(); ++g)
    for (int f = 0; f < k; ++f)
      (fold_of[g] == f ? folds[static_cast<std::size_t>(f)].test : folds[static_cast<std::size_t>(f)].train)
          .push_back(static_cast<int>(g));
  if (scheme != nullptr) *scheme = kind;
  return folds;
}

namespace {

std::vector<LabelledCrfGraph> pick(std::span<const LabelledCrfGraph> graphs, const std::vector<int>& idx) {
  std::vector<LabelledCrfGraph> out;
  out.reserve(idx.size());
  for (int i : idx) out.push_back(graphs[static_cast<std::size_t>(i)]);
  return out;
}

// Trains `model` (from its current weights) with the given strengths on
// `train_graphs` (without edges when l2_edge is kNoEdges).
TrainingSummary fit_in_place(CrfModel& model, std::span<const LabelledCrfGraph> train_graphs,
                             ObjectiveOptions objective, const TrainerOptions& trainer, double l2_node, double l2_edge,
                             bool standardize) {
  objective.l2_node = l2_node;
  TrainingSummary s;
  if (l2_edge == kNoEdges) {
    objective.l2_edge = 0.0;
    const std::vector<LabelledCrfGraph> local = drop_edges(train_graphs);
    s = train(model, local, objective, trainer, standardize);
  } else {
    objective.l2_edge = l2_edge;
    s = train(model, train_graphs, objective, trainer, standardize);
  }
  s.l2_edge = l2_edge;
  return s;
}

CrfModel zero_weights(const CrfModel& prototype) {
  CrfModel model = prototype;
  const std::vector<double> zero(static_cast<std::size_t>(model.num_parameters()), 0.0);
  model.set_parameters(zero);
  return model;
}

// The inner folds' data, each fold's training and test graphs copied once.
struct FoldData {
  std::vector<LabelledCrfGraph> train;
  std::vector<LabelledCrfGraph> test;
  std::vector<LabelledCrfGraph> test_local;  // test graphs without edges
};

// Runs `job(fold)` for every fold on `threads` threads; rethrows the first
// error.
template <class Job>
void for_each_fold(std::size_t folds, int threads, const Job& job) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    for (std::size_t f = next++; f < folds; f = next++) {
      try {
        job(f);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(folds)));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// Scores a path of candidates of one model structure. In each fold the
// candidates are trained in order of decreasing regularisation, each from
// the weights of the one before (a warm start; the objectives are convex, so
// the end point is the same as from zero up to the stopping tolerance), the
// first from `start` (per fold; empty: zero weights).
class Scorer {
 public:
  Scorer(std::span<const LabelledCrfGraph> graphs, const std::vector<Fold>& folds, const ObjectiveOptions& objective,
         const TrainerOptions& trainer, const MapSolver& solver, const SelectionOptions& options, int threads,
         bool standardize)
      : objective_(objective), trainer_(trainer), solver_(solver), threads_(threads), standardize_(standardize) {
    if (options.score == SelectionScore::kLogLoss) marginals_ = make_marginal_solver(options.marginal_method);
    objective_.num_threads = 1;  // the folds run in parallel instead
    trainer_.callback = {};
    trainer_.ftol_rel = std::max(trainer_.ftol_rel, options.ftol_rel);
    for (const Fold& f : folds) {
      std::vector<int> train = f.train;
      if (options.max_graphs > 0 && static_cast<int>(train.size()) > options.max_graphs) {
        std::vector<int> kept;
        const std::size_t n = train.size();
        const std::size_t m = static_cast<std::size_t>(options.max_graphs);
        for (std::size_t i = 0; i < m; ++i) kept.push_back(train[i * n / m]);
        train = std::move(kept);
      }
      FoldData d{pick(graphs, train), pick(graphs, f.test), {}};
      d.test_local = drop_edges(d.test);
      data_.push_back(std::move(d));
    }
  }

  std::size_t folds() const { return data_.size(); }

  // Scores `cands` (in place). Returns, per fold, the trained weights of
  // each candidate (in `cands` order).
  std::vector<std::vector<std::vector<double>>> score(const CrfModel& prototype, std::vector<SelectionCandidate>& cands,
                                                      const std::vector<std::vector<double>>& start) const {
    const std::size_t n = data_.size();
    std::vector<std::size_t> order(cands.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      if (cands[a].l2_edge != cands[b].l2_edge) return cands[a].l2_edge > cands[b].l2_edge;
      return cands[a].l2_node > cands[b].l2_node;
    });
    std::vector<std::vector<int>> correct(n, std::vector<int>(cands.size(), 0));
    std::vector<std::vector<int>> total(n, std::vector<int>(cands.size(), 0));
    std::vector<std::vector<double>> loss(n, std::vector<double>(cands.size(), 0.0));
    std::vector<std::vector<std::vector<double>>> weights(n, std::vector<std::vector<double>>(cands.size()));
    for_each_fold(n, threads_, [&](std::size_t f) {
      const FoldData& d = data_[f];
      WorkspaceSlot workspace;  // the solver's buffers, for every candidate and graph of the fold
      WorkspaceSlot marginal_workspace;
      CrfModel model = zero_weights(prototype);
      if (!start.empty() && !start[f].empty()) model.set_parameters(start[f]);
      for (std::size_t k : order) {
        const SelectionCandidate& c = cands[k];
        fit_in_place(model, d.train, objective_, trainer_, c.l2_node, c.l2_edge, standardize_);
        weights[f][k].assign(model.parameters().begin(), model.parameters().end());
        const std::vector<LabelledCrfGraph>& test = c.l2_edge == kNoEdges ? d.test_local : d.test;
        // Each held-out graph instantiated once, for its MAP labels and (under
        // the log-loss) its marginals; the solvers' buffers kept per fold.
        for (const LabelledCrfGraph& g : test) {
          const FactorGraph fg = instantiate(model, g.graph);
          const Assignment pred = solver_.solve_map_reusing(fg, workspace).assignment;
          for (std::size_t i = 0; i < g.labels.size(); ++i) {
            if (g.labels[i] < 0) continue;  // unlabelled
            ++total[f][k];
            correct[f][k] += pred[i] == g.labels[i];
          }
          if (!marginals_) continue;
          const MarginalResult m = marginals_->solve_marginals_reusing(fg, marginal_workspace);
          for (std::size_t i = 0; i < g.labels.size(); ++i) {
            if (g.labels[i] < 0) continue;
            double b = m.variable_beliefs[i](g.labels[i]);
            if (!(b >= kLogLossFloor)) b = kLogLossFloor;  // NaN too
            loss[f][k] -= std::log(b);
          }
        }
      }
    });
    for (std::size_t k = 0; k < cands.size(); ++k) {
      cands[k].correct = 0;
      cands[k].total = 0;
      cands[k].fold_correct.assign(n, 0);
      cands[k].fold_total.assign(n, 0);
      cands[k].log_loss_sum = 0.0;
      cands[k].fold_log_loss_sum.clear();
      if (marginals_) cands[k].fold_log_loss_sum.assign(n, 0.0);
      for (std::size_t f = 0; f < n; ++f) {
        cands[k].correct += correct[f][k];
        cands[k].total += total[f][k];
        cands[k].fold_correct[f] = correct[f][k];
        cands[k].fold_total[f] = total[f][k];
        if (marginals_) {
          cands[k].log_loss_sum += loss[f][k];
          cands[k].fold_log_loss_sum[f] = loss[f][k];
        }
      }
    }
    return weights;
  }

 private:
  ObjectiveOptions objective_;
  TrainerOptions trainer_;
  const MapSolver& solver_;
  std::unique_ptr<MarginalSolver> marginals_;  // the log-loss's; null under the accuracy
  int threads_;
  bool standardize_;
  std::vector<FoldData> data_;
};

// a scores higher than b (the pooled accuracy compared exactly, or the mean
// log-loss, lower being higher).
int compare_scores(const SelectionCandidate& a, const SelectionCandidate& b, SelectionScore score) {
  if (score == SelectionScore::kLogLoss) {
    const double x = a.score(score);
    const double y = b.score(score);
    return x > y ? 1 : x < y ? -1 : 0;
  }
  const long lhs = static_cast<long>(a.correct) * b.total;
  const long rhs = static_cast<long>(b.correct) * a.total;
  return lhs > rhs ? 1 : lhs < rhs ? -1 : 0;
}

// a regularises more than b: a larger l2_edge (no edges largest), then a
// larger l2_node.
int compare_strengths(const SelectionCandidate& a, const SelectionCandidate& b) {
  if (a.l2_edge != b.l2_edge) return a.l2_edge > b.l2_edge ? 1 : -1;
  if (a.l2_node != b.l2_node) return a.l2_node > b.l2_node ? 1 : -1;
  return 0;
}

// a better than b: a higher score, or an equal score and stronger
// regularisation.
bool better(const SelectionCandidate& a, const SelectionCandidate& b, SelectionScore score) {
  const int s = compare_scores(a, b, score);
  return s != 0 ? s > 0 : compare_strengths(a, b) > 0;
}

// The rule's pick among r.candidates[pool]: an index into r.candidates, -1
// for an empty pool.
int choose_in(const std::vector<SelectionCandidate>& all, const std::vector<int>& pool, SelectionRule rule,
              SelectionScore score, const DefaultStrengths& defaults) {
  std::vector<SelectionCandidate> cands;
  cands.reserve(pool.size());
  for (int i : pool) cands.push_back(all[static_cast<std::size_t>(i)]);
  const int k = choose_candidate(cands, rule, score, defaults);
  return k < 0 ? -1 : pool[static_cast<std::size_t>(k)];
}

// Whether two variants' node types are the same (their local models have
// the same parameters).
bool same_node_types(const CrfModel& a, const CrfModel& b) {
  if (a.num_node_types() != b.num_node_types()) return false;
  for (int t = 0; t < a.num_node_types(); ++t)
    if (a.node_type(t) != b.node_type(t)) return false;
  return true;
}

}  // namespace

int choose_candidate(std::span<const SelectionCandidate> candidates, SelectionRule rule, SelectionScore score,
                     const DefaultStrengths& defaults) {
  if (candidates.empty()) return -1;
  std::size_t best = 0;
  for (std::size_t k = 1; k < candidates.size(); ++k)
    if (better(candidates[k], candidates[best], score)) best = k;
  if (rule == SelectionRule::kBest) return static_cast<int>(best);
  const SelectionCandidate& b = candidates[best];
  if (rule == SelectionRule::kPreferDefault) {
    const bool local = std::all_of(candidates.begin(), candidates.end(),
                                   [](const SelectionCandidate& c) { return c.l2_edge == kNoEdges; });
    int at_default = -1;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const SelectionCandidate& c = candidates[k];
      if (local ? c.l2_node != defaults.l2_node : c.l2_edge != defaults.l2_edge) continue;
      if (at_default < 0 || better(c, candidates[static_cast<std::size_t>(at_default)], score))
        at_default = static_cast<int>(k);
    }
    if (at_default < 0) return static_cast<int>(best);
    const SelectionCandidate& d = candidates[static_cast<std::size_t>(at_default)];
    return b.score(score) - d.score(score) > b.standard_error(score) ? static_cast<int>(best) : at_default;
  }
  const auto within = [&](const SelectionCandidate& c) {
    if (rule == SelectionRule::kOneSe) return c.score(score) >= b.score(score) - b.standard_error(score);
    // paired-se: the deficit fold by fold, over the folds both were scored on.
    std::vector<double> d;
    for (std::size_t f = 0; f < c.fold_total.size() && f < b.fold_total.size(); ++f) {
      const auto sb = fold_score(b, f, score);
      const auto sc = fold_score(c, f, score);
      if (sb && sc) d.push_back(*sb - *sc);
    }
    if (d.size() < 2) return compare_scores(c, b, score) >= 0;
    const MeanSe m = mean_se(d);
    return m.mean <= m.se;
  };
  std::size_t pick = best;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (k == pick || !within(candidates[k])) continue;
    const int s = compare_strengths(candidates[k], candidates[pick]);
    if (s > 0 || (s == 0 && compare_scores(candidates[k], candidates[pick], score) > 0)) pick = k;
  }
  return static_cast<int>(pick);
}

SelectionResult select_hyperparameters(std::span<const ModelVariant> variants, std::span<const LabelledCrfGraph> graphs,
                                       const ObjectiveOptions& objective, const TrainerOptions& trainer,
                                       const MapSolver& solver, const SelectionOptions& options, bool standardize) {
  options.validate();
  objective.validate();
  trainer.validate();
  if (variants.empty()) throw OptionsError("select_hyperparameters: no model variant given");
  const Stopwatch watch;
  SelectionResult r;
  r.solver = solver.name();
  r.rule = options.rule;
  r.default_strengths = options.default_strengths;
  r.score = options.score;
  if (options.score == SelectionScore::kLogLoss) r.marginal_solver = to_string(options.marginal_method);
  const std::vector<Fold> folds = inner_folds(graphs, options.folds, &r.scheme);
  r.folds = static_cast<int>(folds.size());
  if (folds.empty()) {
    r.note = "not selected: inner cross-validation needs at least two training graphs";
    return r;
  }
  const int threads = options.num_threads > 0 ? options.num_threads
                                              : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const Scorer scorer(graphs, folds, objective, trainer, solver, options, threads, standardize);

  // Variants with the same node types (edge ties apart) share step 1; a
  // variant whose node types differ (another unary mode) has its own. With
  // one such group, step 1's candidates carry no variant name.
  std::vector<std::size_t> group_of(variants.size());
  std::vector<std::size_t> leaders;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    std::size_t g = 0;
    while (g < leaders.size() && !same_node_types(variants[leaders[g]].prototype, variants[v].prototype)) ++g;
    if (g == leaders.size()) leaders.push_back(v);
    group_of[v] = g;
  }

  // Step 1: l2_node on the local model, per group.
  struct LocalChoice {
    double l2_node = 0.0;
    std::size_t best = 0;  // index in that group's candidates
    std::vector<std::vector<std::vector<double>>> weights;
  };
  std::vector<LocalChoice> local_choice(leaders.size());
  std::vector<int> locals;  // each group's pick, indices in r.candidates
  for (std::size_t g = 0; g < leaders.size(); ++g) {
    const ModelVariant& leader = variants[leaders[g]];
    std::vector<SelectionCandidate> local;
    for (double l2n : options.grid.l2_node) {
      SelectionCandidate c;
      c.variant = leaders.size() > 1 ? leader.name : std::string();
      c.l2_node = l2n;
      c.l2_edge = kNoEdges;
      local.push_back(std::move(c));
    }
    LocalChoice& lc = local_choice[g];
    lc.weights = scorer.score(leader.prototype, local, {});
    lc.best = static_cast<std::size_t>(choose_candidate(local, options.rule, options.score, options.default_strengths));
    lc.l2_node = local[lc.best].l2_node;
    locals.push_back(static_cast<int>(r.candidates.size() + lc.best));
    r.candidates.insert(r.candidates.end(), local.begin(), local.end());
  }
  // The final pick is among the step-2 candidates, with the groups' local
  // picks when "no edges" competes (or when there is no step 2).
  std::vector<int> pool;
  if (options.grid.allow_no_edges) pool = locals;

  // Step 2: l2_edge per variant, with its group's l2_node, each fold starting
  // from its local model's node weights.
  const bool has_edges =
      std::any_of(graphs.begin(), graphs.end(), [](const LabelledCrfGraph& g) { return !g.graph.edges.empty(); });
  if (has_edges && variants.front().prototype.num_edge_types() > 0 && !options.grid.l2_edge.empty()) {
    for (std::size_t vi = 0; vi < variants.size(); ++vi) {
      const ModelVariant& v = variants[vi];
      const LocalChoice& lc = local_choice[group_of[vi]];
      std::vector<std::vector<double>> start(scorer.folds());
      const int node_weights = v.prototype.num_node_parameters();
      for (std::size_t f = 0; f < start.size(); ++f) {
        const std::vector<double>& w = lc.weights[f][lc.best];
        start[f].assign(static_cast<std::size_t>(v.prototype.num_parameters()), 0.0);
        std::copy(w.begin(), w.begin() + node_weights, start[f].begin());
      }
      std::vector<SelectionCandidate> cands;
      for (double l2e : options.grid.l2_edge) {
        SelectionCandidate c;
        c.variant = v.name;
        c.l2_node = lc.l2_node;
        c.l2_edge = l2e;
        cands.push_back(std::move(c));
      }
      scorer.score(v.prototype, cands, start);
      for (SelectionCandidate& c : cands) {
        pool.push_back(static_cast<int>(r.candidates.size()));
        r.candidates.push_back(std::move(c));
      }
    }
  }
  if (pool.empty()) pool = locals;
  r.chosen = choose_in(r.candidates, pool, options.rule, options.score, options.default_strengths);
  r.seconds = watch.seconds();
  return r;
}

SelectedModel train_selected(std::span<const ModelVariant> variants, std::span<const LabelledCrfGraph> graphs,
                             const ObjectiveOptions& objective, const TrainerOptions& trainer, const MapSolver& solver,
                             const SelectionOptions& options, bool standardize) {
  SelectionResult sel = select_hyperparameters(variants, graphs, objective, trainer, solver, options, standardize);
  const SelectionCandidate* best = sel.best();
  const ModelVariant* variant = &variants.front();
  double l2_node = objective.l2_node;
  double l2_edge = objective.l2_edge;
  if (best != nullptr) {
    for (const ModelVariant& v : variants)
      if (v.name == best->variant) variant = &v;
    l2_node = best->l2_node;
    l2_edge = best->l2_edge;
  }
  SelectedModel out{zero_weights(variant->prototype), {}, variant->name};
  out.training = fit_in_place(out.model, graphs, objective, trainer, l2_node, l2_edge, standardize);
  out.training.selection = std::move(sel);
  return out;
}

std::vector<UnaryMode> unary_modes_to_compare(std::span<const UnaryMode> modes,
                                              std::span<const LabelledCrfGraph> graphs) {
  const bool confidences = std::any_of(graphs.begin(), graphs.end(), [](const LabelledCrfGraph& g) {
    return std::any_of(g.graph.nodes.begin(), g.graph.nodes.end(),
                       [](const CrfNode& n) { return !n.confidence.empty(); });
  });
  if (confidences || modes.empty()) return {modes.begin(), modes.end()};
  return {modes.front()};
}

}  // namespace pgm
