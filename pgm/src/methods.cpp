#include "pgm/methods.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

#include "pgm/brute_force.hpp"
#include "pgm/greedy_icm.hpp"
#include "pgm/icm.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/trw_s.hpp"
#include "pgm/graph_cut.hpp"
#include "pgm/alpha_expansion.hpp"
#include "pgm/alpha_beta_swap.hpp"
#include "pgm/gibbs.hpp"
#include "pgm/mean_field.hpp"

namespace pgm {

namespace {

struct MethodInfo {
  Method method;
  const char* name;
  bool map;
  bool marginals;
  const char* params;  // help text
};

constexpr MethodInfo kMethods[] = {
    {Method::kBruteForce, "brute-force", true, true, "max_states=N (largest joint state count, default 16777216)"},
    {Method::kJunctionTree, "junction-tree", true, true,
     "heuristic=min_fill|min_degree|min_weight, max_memory_mib=N (0: half of the physical memory), "
     "max_clique_states=N (0: no limit)"},
    {Method::kIcm, "icm", true, false,
     "order=index|random, start=unary|random, max_sweeps=N (1000), restarts=N (0), seed=N (1)"},
    {Method::kGreedyIcm, "greedy-icm", true, false, "start=unary|random, max_steps=N (1000000), seed=N (1)"},
    {Method::kLoopyBp, "lbp", true, true,
     "schedule=parallel|sequential|residual (sequential), semiring=sum|max (marginals: sum, MAP: max), "
     "damping=D in [0,1) (0), tol=T (1e-9), max_iter=N (1000), fast_path=0|1 (1)"},
    {Method::kTrwS, "trw-s", true, false, "max_iter=N (100), tol=T (1e-6, energy units relative to 1+|E|)"},
    {Method::kGraphCut, "graph-cut", true, false, "non_submodular=reject|truncate (reject)"},
    {Method::kAlphaExpansion, "alpha-expansion", true, false,
     "max_sweeps=N (100), non_submodular=truncate|reject (truncate)"},
    {Method::kAlphaBetaSwap, "alpha-beta-swap", true, false,
     "max_sweeps=N (100), non_submodular=truncate|reject (truncate)"},
    {Method::kGibbs, "gibbs", true, true,
     "seed=N (0), burn_in=N (100), samples=N (1000), thinning=N (1), rao_blackwell=0|1 (1)"},
    {Method::kMeanField, "mean-field", true, true,
     "max_iter=N (1000), tol=T (1e-9), damping=D in [0,1) (0), init=unary|uniform (unary)"},
};

const MethodInfo& info(Method m) {
  for (const MethodInfo& i : kMethods) {
    if (i.method == m) return i;
  }
  throw OptionsError("unknown method enum value " + std::to_string(static_cast<int>(m)));
}

// Reads the parameters a method knows and rejects the rest.
class ParamReader {
 public:
  ParamReader(Method m, const MethodParams& p) : method_(to_string(m)), params_(p) {}

  const std::string* find(const std::string& key) {
    known_.insert(key);
    const auto it = params_.find(key);
    return it == params_.end() ? nullptr : &it->second;
  }

  template <class T>
  void integer(const std::string& key, T& out) {
    const std::string* v = find(key);
    if (!v) return;
    T x{};
    const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
    if (ec != std::errc() || ptr != v->data() + v->size()) {
      throw OptionsError(method_ + ": parameter '" + key + "' expects an integer, got '" + *v + "'");
    }
    out = x;
  }

  void real(const std::string& key, double& out) {
    const std::string* v = find(key);
    if (!v) return;
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v->size() || std::isnan(x)) {
      throw OptionsError(method_ + ": parameter '" + key + "' expects a number, got '" + *v + "'");
    }
    out = x;
  }

  void boolean(const std::string& key, bool& out) {
    const std::string* v = find(key);
    if (!v) return;
    if (*v == "1" || *v == "true" || *v == "yes" || *v == "on") {
      out = true;
    } else if (*v == "0" || *v == "false" || *v == "no" || *v == "off") {
      out = false;
    } else {
      throw OptionsError(method_ + ": parameter '" + key + "' expects 0 or 1, got '" + *v + "'");
    }
  }

  template <class E, class Parse>
  void choice(const std::string& key, E& out, Parse parse) {
    const std::string* v = find(key);
    if (!v) return;
    try {
      out = parse(*v);
    } catch (const OptionsError& e) {
      throw OptionsError(method_ + ": parameter " + e.what());
    }
  }

  /// Throws naming every parameter that was not read.
  void finish() const {
    std::string bad;
    for (const auto& [k, v] : params_) {
      if (!known_.count(k)) bad += (bad.empty() ? "'" : ", '") + k + "'";
    }
    if (bad.empty()) return;
    std::string known;
    for (const auto& k : known_) known += (known.empty() ? "" : ", ") + k;
    throw OptionsError(method_ + ": unknown parameter" + (bad.find(',') != std::string::npos ? "s " : " ") + bad +
                       " (known: " + (known.empty() ? "none" : known) + ")");
  }

  /// Rethrows a validation error with the method name in front.
  template <class Options>
  void validate(const Options& o) const {
    try {
      o.validate();
    } catch (const OptionsError& e) {
      throw OptionsError(method_ + ": " + e.what());
    }
  }

 private:
  std::string method_;
  const MethodParams& params_;
  std::set<std::string> known_;
};

// The options of method `m` from `params`: `read(reader, options)` reads
// each parameter into its field; unknown parameters and invalid options
// throw OptionsError naming the method.
template <class Options, class Read>
Options read_options(Method m, const MethodParams& params, Read&& read) {
  ParamReader r(m, params);
  Options o;
  read(r, o);
  r.finish();
  r.validate(o);
  return o;
}

IcmStart parse_cli_start(std::string_view s) {
  if (s == "given")
    throw OptionsError("start: 'given' needs an assignment and is not available here; use 'unary' or 'random'");
  return parse_icm_start(s);
}

IcmOptions icm_options(const MethodParams& p) {
  return read_options<IcmOptions>(Method::kIcm, p, [](ParamReader& r, IcmOptions& o) {
    r.choice("order", o.order, parse_icm_order);
    r.choice("start", o.start, parse_cli_start);
    r.integer("max_sweeps", o.max_sweeps);
    r.integer("restarts", o.restarts);
    r.integer("seed", o.seed);
  });
}

GreedyIcmOptions greedy_icm_options(const MethodParams& p) {
  return read_options<GreedyIcmOptions>(Method::kGreedyIcm, p, [](ParamReader& r, GreedyIcmOptions& o) {
    r.choice("start", o.start, parse_cli_start);
    r.integer("max_steps", o.max_steps);
    r.integer("seed", o.seed);
  });
}

LoopyBpOptions lbp_options(const MethodParams& p) {
  return read_options<LoopyBpOptions>(Method::kLoopyBp, p, [](ParamReader& r, LoopyBpOptions& o) {
    r.choice("schedule", o.schedule, parse_bp_schedule);
    if (r.find("semiring")) {
      BpSemiring s{};
      r.choice("semiring", s, parse_bp_semiring);
      o.semiring = s;
    }
    r.real("damping", o.damping);
    r.real("tol", o.tolerance);
    r.integer("max_iter", o.max_iterations);
    r.boolean("fast_path", o.pairwise_fast_path);
  });
}

BruteForceOptions brute_force_options(const MethodParams& p) {
  return read_options<BruteForceOptions>(
      Method::kBruteForce, p, [](ParamReader& r, BruteForceOptions& o) { r.integer("max_states", o.max_states); });
}

JunctionTreeOptions junction_tree_options(const MethodParams& p) {
  return read_options<JunctionTreeOptions>(Method::kJunctionTree, p, [](ParamReader& r, JunctionTreeOptions& o) {
    r.choice("heuristic", o.heuristic, [](std::string_view s) {
      const EliminationHeuristic h = parse_elimination_heuristic(s);
      if (h == EliminationHeuristic::kGiven) {
        throw OptionsError("heuristic: 'given' needs an order and is not available here");
      }
      return h;
    });
    r.integer("max_clique_states", o.max_clique_states);
    std::uint64_t mib = 0;
    r.integer("max_memory_mib", mib);
    if (mib > (std::uint64_t{1} << 43)) throw OptionsError("junction-tree: max_memory_mib is too large");
    o.max_memory_bytes = mib << 20;
  });
}

TrwS::Options trw_s_options(const MethodParams& p) {
  return read_options<TrwS::Options>(Method::kTrwS, p, [](ParamReader& r, TrwS::Options& o) {
    r.integer("max_iter", o.max_iterations);
    r.real("tol", o.tolerance);
  });
}

GraphCut::Options graph_cut_options(const MethodParams& p) {
  return read_options<GraphCut::Options>(Method::kGraphCut, p, [](ParamReader& r, GraphCut::Options& o) {
    r.choice("non_submodular", o.non_submodular, parse_non_submodular);
  });
}

MoveMakingOptions move_options(Method m, const MethodParams& p) {
  return read_options<MoveMakingOptions>(m, p, [](ParamReader& r, MoveMakingOptions& o) {
    r.integer("max_sweeps", o.max_sweeps);
    r.choice("non_submodular", o.non_submodular, parse_non_submodular);
  });
}

Gibbs::Options gibbs_options(const MethodParams& p) {
  return read_options<Gibbs::Options>(Method::kGibbs, p, [](ParamReader& r, Gibbs::Options& o) {
    r.integer("seed", o.seed);
    r.integer("burn_in", o.burn_in);
    r.integer("samples", o.num_samples);
    r.integer("thinning", o.thinning);
    r.boolean("rao_blackwell", o.rao_blackwell);
  });
}

MeanField::Options mean_field_options(const MethodParams& p) {
  return read_options<MeanField::Options>(Method::kMeanField, p, [](ParamReader& r, MeanField::Options& o) {
    r.integer("max_iter", o.max_iterations);
    r.real("tol", o.tolerance);
    r.real("damping", o.damping);
    r.choice("init", o.init, parse_mean_field_init);
  });
}

}  // namespace

std::string to_string(Method m) { return info(m).name; }

Method parse_method(std::string_view name) {
  std::string known;
  for (const MethodInfo& i : kMethods) {
    if (name == i.name) return i.method;
    known += (known.empty() ? "" : ", ") + std::string(i.name);
  }
  throw OptionsError("unknown inference method '" + std::string(name) + "' (known: " + known + ")");
}

std::vector<Method> all_methods() {
  std::vector<Method> r;
  for (const MethodInfo& i : kMethods) r.push_back(i.method);
  return r;
}

bool supports_map(Method m) { return info(m).map; }
bool supports_marginals(Method m) { return info(m).marginals; }

std::string describe_params(Method m) { return info(m).params; }

std::unique_ptr<MapSolver> make_map_solver(Method m, const MethodParams& params) {
  switch (m) {
    case Method::kBruteForce: return std::make_unique<BruteForce>(brute_force_options(params));
    case Method::kJunctionTree: return std::make_unique<JunctionTree>(junction_tree_options(params));
    case Method::kIcm: return std::make_unique<Icm>(icm_options(params));
    case Method::kGreedyIcm: return std::make_unique<GreedyIcm>(greedy_icm_options(params));
    case Method::kLoopyBp: return std::make_unique<LoopyBp>(lbp_options(params));
    case Method::kTrwS: return std::make_unique<TrwS>(trw_s_options(params));
    case Method::kGraphCut: return std::make_unique<GraphCut>(graph_cut_options(params));
    case Method::kAlphaExpansion: return std::make_unique<AlphaExpansion>(move_options(m, params));
    case Method::kAlphaBetaSwap: return std::make_unique<AlphaBetaSwap>(move_options(m, params));
    case Method::kGibbs: return std::make_unique<Gibbs>(gibbs_options(params));
    case Method::kMeanField: return std::make_unique<MeanField>(mean_field_options(params));
  }
  throw OptionsError(to_string(m) + " does not compute MAP assignments");
}

std::unique_ptr<MarginalSolver> make_marginal_solver(Method m, const MethodParams& params) {
  switch (m) {
    case Method::kBruteForce: return std::make_unique<BruteForce>(brute_force_options(params));
    case Method::kJunctionTree: return std::make_unique<JunctionTree>(junction_tree_options(params));
    case Method::kLoopyBp: return std::make_unique<LoopyBp>(lbp_options(params));
    case Method::kGibbs: return std::make_unique<Gibbs>(gibbs_options(params));
    case Method::kMeanField: return std::make_unique<MeanField>(mean_field_options(params));
    case Method::kIcm:
    case Method::kGreedyIcm:
    case Method::kTrwS:
    case Method::kGraphCut:
    case Method::kAlphaExpansion:
    case Method::kAlphaBetaSwap: break;
  }
  throw OptionsError(to_string(m) + " does not compute marginals (use one of: brute-force, junction-tree, lbp)");
}

}  // namespace pgm
