#include "pgm/methods.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <utility>

#include "pgm/enum_names.hpp"

namespace pgm {

namespace {

// ---------------------------------------------------------------------------
// The visitors that walk a bind function. Every bind function calls, per
// option, one of: integer, mebibytes, real, boolean, choice, optional_choice.

std::string real_text(double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, ptr) : std::to_string(x);
}

std::string bool_text(bool b) { return b ? "1" : "0"; }

// Records each option with the value its field holds: run on a
// default-constructed Options it gives the defaults, on any other the values
// to print.
class Describer {
 public:
  template <class T>
  void integer(const char* name, const T& field, const char* help) {
    add(name, OptionKind::kInteger, std::to_string(field), help);
  }
  void mebibytes(const char* name, const std::uint64_t& bytes, const char* help) {
    add(name, OptionKind::kInteger, std::to_string(bytes >> 20), help);
  }
  void real(const char* name, const double& field, const char* help) {
    add(name, OptionKind::kReal, real_text(field), help);
  }
  void boolean(const char* name, const bool& field, const char* help) {
    add(name, OptionKind::kBoolean, bool_text(field), help);
  }
  template <class E>
  void choice(const char* name, const E& field, std::initializer_list<E> allowed, const char* help) {
    OptionInfo& o = add(name, OptionKind::kChoice, to_string(field), help);
    for (E e : allowed) o.choices.push_back(to_string(e));
  }
  template <class E>
  void optional_choice(const char* name, const std::optional<E>& field, const char* unset,
                       std::initializer_list<E> allowed, const char* help) {
    OptionInfo& o = add(name, OptionKind::kChoice, field ? to_string(*field) : std::string(unset), help);
    o.choices.emplace_back(unset);
    for (E e : allowed) o.choices.push_back(to_string(e));
  }

  std::vector<OptionInfo> options;

 private:
  OptionInfo& add(const char* name, OptionKind kind, std::string value, const char* help) {
    options.push_back(OptionInfo{name, kind, std::move(value), help, {}});
    return options.back();
  }
};

// Reads the options a method knows from `key=value` parameters and rejects
// the rest. Errors name the method and the option.
class Parser {
 public:
  Parser(std::string method, const MethodParams& p) : method_(std::move(method)), params_(p) {}

  template <class T>
  void integer(const char* name, T& field, const char*) {
    const std::string* v = find(name);
    if (!v) return;
    T x{};
    const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
    if (v->empty() || ec != std::errc() || ptr != v->data() + v->size()) {
      fail(name, std::is_signed_v<T> ? "an integer" : "a non-negative integer", *v);
    }
    field = x;
  }

  void mebibytes(const char* name, std::uint64_t& bytes, const char* help) {
    if (!params_.count(name)) {
      find(name);
      return;
    }
    std::uint64_t mib = 0;
    integer(name, mib, help);
    if (mib > (std::uint64_t{1} << 43)) fail(name, "at most 2^43 (MiB)", params_.at(name));
    bytes = mib << 20;
  }

  void real(const char* name, double& field, const char*) {
    const std::string* v = find(name);
    if (!v) return;
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v->size() || std::isnan(x)) fail(name, "a number", *v);
    field = x;
  }

  void boolean(const char* name, bool& field, const char*) {
    const std::string* v = find(name);
    if (!v) return;
    if (*v == "1" || *v == "true" || *v == "yes" || *v == "on") {
      field = true;
    } else if (*v == "0" || *v == "false" || *v == "no" || *v == "off") {
      field = false;
    } else {
      fail(name, "0 or 1", *v);
    }
  }

  template <class E>
  void choice(const char* name, E& field, std::initializer_list<E> allowed, const char*) {
    const std::string* v = find(name);
    if (!v) return;
    std::string names;
    for (E e : allowed) {
      if (*v == to_string(e)) {
        field = e;
        return;
      }
      names += (names.empty() ? "" : ", ") + to_string(e);
    }
    fail(name, "one of " + names, *v);
  }

  template <class E>
  void optional_choice(const char* name, std::optional<E>& field, const char* unset, std::initializer_list<E> allowed,
                       const char*) {
    const std::string* v = find(name);
    if (!v) return;
    if (*v == unset) {
      field.reset();
      return;
    }
    std::string names = unset;
    for (E e : allowed) {
      if (*v == to_string(e)) {
        field = e;
        return;
      }
      names += ", " + to_string(e);
    }
    fail(name, "one of " + names, *v);
  }

  /// Throws naming every parameter that was not read.
  void finish() const {
    std::string bad;
    for (const auto& [k, v] : params_) {
      if (!known_.count(k)) bad += (bad.empty() ? "'" : ", '") + k + "'";
    }
    if (bad.empty()) return;
    std::string known;
    for (const auto& k : order_) known += (known.empty() ? "" : ", ") + k;
    throw OptionsError(method_ + ": unknown parameter" + (bad.find(',') != std::string::npos ? "s " : " ") + bad +
                       " (known: " + (known.empty() ? "none" : known) + ")");
  }

 private:
  const std::string* find(const std::string& key) {
    known_.insert(key);
    order_.push_back(key);
    const auto it = params_.find(key);
    return it == params_.end() ? nullptr : &it->second;
  }

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& got) const {
    throw OptionsError(method_ + ": parameter '" + key + "' expects " + expected + ", got '" + got + "'");
  }

  std::string method_;
  const MethodParams& params_;
  std::set<std::string> known_;
  std::vector<std::string> order_;
};

// The time limit every iterative method's Options has (pgm/run_monitor.hpp).
template <class V, class O>
void bind_time_limit(V& v, O& o) {
  v.real("max_seconds", o.max_seconds,
         "wall-time limit of a solve in seconds (0 or inf: none); a run cut by it is not converged");
}

// ---------------------------------------------------------------------------
// The registry entries. Each names its method, its solver class and Options,
// its capabilities, and binds every option the command line sets. A new
// method adds one entry here and lists it in Entries below (plus its enum
// value and SolverOptions alternative in methods.hpp).

struct BruteForceEntry {
  static constexpr Method kMethod = Method::kBruteForce;
  static constexpr const char* kName = "brute-force";
  static constexpr const char* kSummary = "exhaustive enumeration of every joint state (tiny models)";
  static constexpr MethodCapabilities kCapabilities{
      .map = true, .marginals = true, .log_z = true, .lower_bound = true, .exact = Exactness::kAlways};
  using Solver = BruteForce;
  using Options = BruteForceOptions;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.integer("max_states", o.max_states, "largest number of joint states accepted (product of the cardinalities)");
  }
};

struct JunctionTreeEntry {
  static constexpr Method kMethod = Method::kJunctionTree;
  static constexpr const char* kName = "junction-tree";
  static constexpr const char* kSummary = "junction tree / variable elimination: exact, cost exponential in the width";
  static constexpr MethodCapabilities kCapabilities{
      .map = true, .marginals = true, .log_z = true, .lower_bound = true, .exact = Exactness::kAlways};
  using Solver = JunctionTree;
  using Options = JunctionTreeOptions;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.choice("heuristic", o.heuristic,
             {EliminationHeuristic::kMinFill, EliminationHeuristic::kMinDegree, EliminationHeuristic::kMinWeight},
             "how the elimination order is chosen");
    v.mebibytes("max_memory_mib", o.max_memory_bytes,
                "largest memory of the tables of one solve in MiB (0: a fixed fraction of the physical memory)");
    v.integer("max_clique_states", o.max_clique_states, "largest number of states of one clique (0: no limit)");
  }
};

struct IcmEntry {
  static constexpr Method kMethod = Method::kIcm;
  static constexpr const char* kName = "icm";
  static constexpr const char* kSummary = "iterated conditional modes: sweeps of single-variable best changes";
  static constexpr MethodCapabilities kCapabilities{.map = true};
  using Solver = Icm;
  using Options = IcmOptions;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.choice("order", o.order, {IcmOrder::kIndex, IcmOrder::kRandom},
             "order of a sweep: by index, or a fresh seeded permutation per sweep");
    v.choice("start", o.start, {IcmStart::kUnaryMaximum, IcmStart::kRandom},
             "start labelling: the maximum of the summed unary factors, or seeded random");
    v.integer("max_sweeps", o.max_sweeps, "upper limit on sweeps per run (>= 1)");
    v.integer("restarts", o.restarts, "additional runs from seeded random starts; the lowest energy wins (>= 0)");
    v.integer("seed", o.seed, "seed of the random orders and starts");
    bind_time_limit(v, o);
  }
};

struct GreedyIcmEntry {
  static constexpr Method kMethod = Method::kGreedyIcm;
  static constexpr const char* kName = "greedy-icm";
  static constexpr const char* kSummary = "ICM that makes the single best flip of the whole model at each step";
  static constexpr MethodCapabilities kCapabilities{.map = true};
  using Solver = GreedyIcm;
  using Options = GreedyIcmOptions;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.choice("start", o.start, {IcmStart::kUnaryMaximum, IcmStart::kRandom},
             "start labelling: the maximum of the summed unary factors, or seeded random");
    v.integer("max_steps", o.max_steps, "upper limit on flips (>= 1)");
    v.integer("seed", o.seed, "seed of the random start");
    bind_time_limit(v, o);
  }
};

struct LoopyBpEntry {
  static constexpr Method kMethod = Method::kLoopyBp;
  static constexpr const char* kName = "lbp";
  static constexpr const char* kSummary =
      "loopy belief propagation: sum-product marginals and Bethe log Z, max-product MAP";
  static constexpr MethodCapabilities kCapabilities{
      .map = true, .marginals = true, .log_z = true, .exact = Exactness::kOnTrees};
  using Solver = LoopyBp;
  using Options = LoopyBpOptions;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.choice("schedule", o.schedule, {BpSchedule::kParallel, BpSchedule::kSequential, BpSchedule::kResidual},
             "message order: all at once, by index, or largest pending change first");
    v.optional_choice("semiring", o.semiring, "auto", {BpSemiring::kSumProduct, BpSemiring::kMaxProduct},
                      "auto: sum-product for marginals, max-product for MAP");
    v.real("damping", o.damping, "weight of the old message in each update, in [0, 1)");
    v.real("tol", o.tolerance, "converged when no message entry changes by more than this (0: run max_iter)");
    v.integer("max_iter", o.max_iterations, "upper limit on iterations (>= 1)");
    v.boolean("fast_path", o.pairwise_fast_path, "use the pairwise implementation when the graph allows it");
    bind_time_limit(v, o);
  }
};

struct TrwSEntry {
  static constexpr Method kMethod = Method::kTrwS;
  static constexpr const char* kName = "trw-s";
  static constexpr const char* kSummary = "sequential tree-reweighted message passing: MAP and a lower bound";
  static constexpr MethodCapabilities kCapabilities{
      .map = true, .lower_bound = true, .pairwise_only = true, .exact = Exactness::kOnTrees};
  using Solver = TrwS;
  using Options = TrwS::Options;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.integer("max_iter", o.max_iterations, "upper limit on iterations (one forward and one backward pass each)");
    v.real("tol", o.tolerance, "energy units: stop when the gap or the bound's rise is below this");
    bind_time_limit(v, o);
  }
};

struct GraphCutEntry {
  static constexpr Method kMethod = Method::kGraphCut;
  static constexpr const char* kName = "graph-cut";
  static constexpr const char* kSummary = "one s-t minimum cut: exact on binary submodular models";
  static constexpr MethodCapabilities kCapabilities{
      .map = true, .lower_bound = true, .pairwise_only = true, .binary_only = true, .exact = Exactness::kOnSubmodular};
  using Solver = GraphCut;
  using Options = GraphCut::Options;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.choice("non_submodular", o.non_submodular, {NonSubmodular::kReject, NonSubmodular::kTruncate},
             "non-submodular terms: refuse the model, or truncate them (no optimality claim)");
  }
};

template <Method M, class S>
struct MoveMakingEntry {
  static constexpr Method kMethod = M;
  static constexpr MethodCapabilities kCapabilities{.map = true, .pairwise_only = true};
  using Solver = S;
  using Options = MoveMakingOptions;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.integer("max_sweeps", o.max_sweeps, "upper limit on sweeps (each tries every move once)");
    v.choice("non_submodular", o.non_submodular, {NonSubmodular::kTruncate, NonSubmodular::kReject},
             "moves with non-submodular terms: truncate them (reported), or refuse the model");
    bind_time_limit(v, o);
  }
};

struct AlphaExpansionEntry : MoveMakingEntry<Method::kAlphaExpansion, AlphaExpansion> {
  static constexpr const char* kName = "alpha-expansion";
  static constexpr const char* kSummary = "alpha-expansion moves by graph cuts";
};

struct AlphaBetaSwapEntry : MoveMakingEntry<Method::kAlphaBetaSwap, AlphaBetaSwap> {
  static constexpr const char* kName = "alpha-beta-swap";
  static constexpr const char* kSummary = "alpha-beta swap moves by graph cuts";
};

struct GibbsEntry {
  static constexpr Method kMethod = Method::kGibbs;
  static constexpr const char* kName = "gibbs";
  static constexpr const char* kSummary = "Gibbs sampling: marginals from samples, the best sample as MAP";
  static constexpr MethodCapabilities kCapabilities{.map = true, .marginals = true};
  using Solver = Gibbs;
  using Options = Gibbs::Options;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.integer("seed", o.seed, "seed of the pseudo-random generator");
    v.integer("burn_in", o.burn_in, "sweeps discarded before the first sample (>= 0)");
    v.integer("samples", o.num_samples, "number of samples collected (>= 1)");
    v.integer("thinning", o.thinning, "sweeps per collected sample (>= 1)");
    v.boolean("rao_blackwell", o.rao_blackwell, "marginals from the conditionals (1) or from label counts (0)");
    bind_time_limit(v, o);
  }
};

struct MeanFieldEntry {
  static constexpr Method kMethod = Method::kMeanField;
  static constexpr const char* kName = "mean-field";
  static constexpr const char* kSummary = "naive mean field: marginals and a lower bound on log Z";
  static constexpr MethodCapabilities kCapabilities{.map = true, .marginals = true, .log_z = true, .log_z_bound = true};
  using Solver = MeanField;
  using Options = MeanField::Options;
  template <class V, class O>
  static void bind(V& v, O& o) {
    v.integer("max_iter", o.max_iterations, "upper limit on sweeps over all variables (>= 1)");
    v.real("tol", o.tolerance, "converged when no q_v(a) changes by more than this (>= 0)");
    v.real("damping", o.damping, "weight of the old q_v in each update, in [0, 1)");
    v.choice("init", o.init, {MeanField::Init::kUnary, MeanField::Init::kUniform},
             "starting point of q: the normalised unary factors, or uniform");
    bind_time_limit(v, o);
  }
};

// Every entry, in enum order.
using Entries = std::tuple<BruteForceEntry, JunctionTreeEntry, IcmEntry, GreedyIcmEntry, LoopyBpEntry, TrwSEntry,
                           GraphCutEntry, AlphaExpansionEntry, AlphaBetaSwapEntry, GibbsEntry, MeanFieldEntry>;

// What the capabilities claim, the classes must do.
template <class E>
constexpr bool consistent() {
  constexpr MethodCapabilities c = E::kCapabilities;
  return c.map == std::is_base_of_v<MapSolver, typename E::Solver> &&
         c.marginals == std::is_base_of_v<MarginalSolver, typename E::Solver> && (!c.log_z || c.marginals) &&
         (!c.log_z_bound || c.log_z) && std::is_constructible_v<typename E::Solver, typename E::Options> &&
         std::is_constructible_v<SolverOptions, typename E::Options>;
}
static_assert(std::apply([](auto... e) { return (consistent<decltype(e)>() && ...); }, Entries{}),
              "a registry entry's capabilities disagree with its solver class");
static_assert(std::tuple_size_v<Entries> == static_cast<std::size_t>(Method::kMeanField) + 1,
              "every Method needs a registry entry");

// The name table of Method, read from the entries (their kName, in enum order).
constexpr auto kMethodNames = std::apply(
    [](auto... e) {
      return std::array<EnumName<Method>, sizeof...(e)>{EnumName<Method>{decltype(e)::kMethod, decltype(e)::kName}...};
    },
    Entries{});
static_assert(std::ranges::none_of(kMethodNames, [](const EnumName<Method>& n) { return n.name.empty(); }),
              "every registry entry needs a name");

// "unknown inference method 'x' (known: brute-force, junction-tree, ...)".
constexpr NameMessage kUnknownMethodMessage{"unknown {what} '{text}' (known: {names})", "", ", "};

constexpr EnumName<Exactness> kExactnessNames[] = {{Exactness::kNever, "no"},
                                                   {Exactness::kOnTrees, "trees"},
                                                   {Exactness::kOnSubmodular, "submodular"},
                                                   {Exactness::kAlways, "always"}};

constexpr EnumName<OptionKind> kOptionKindNames[] = {{OptionKind::kInteger, "integer"},
                                                     {OptionKind::kReal, "real"},
                                                     {OptionKind::kBoolean, "boolean"},
                                                     {OptionKind::kChoice, "choice"}};

// Returns f(Entry{}) for the entry of `m`.
template <class F>
auto with_entry(Method m, F&& f) {
  using R = decltype(f(IcmEntry{}));
  std::optional<R> out;
  std::apply(
      [&](auto... e) {
        (
            [&](auto entry) {
              if (!out && decltype(entry)::kMethod == m) out.emplace(f(entry));
            }(e),
            ...);
      },
      Entries{});
  if (!out) throw OptionsError("unknown method enum value " + std::to_string(static_cast<int>(m)));
  return R(std::move(*out));
}

template <class E>
std::vector<OptionInfo> describe(const typename E::Options& o) {
  Describer d;
  E::bind(d, o);
  return std::move(d.options);
}

std::string method_list(bool (*wanted)(const MethodCapabilities&)) {
  std::string s;
  for (const MethodInfo& i : method_infos()) {
    if (wanted(i.capabilities)) s += (s.empty() ? "" : ", ") + i.name;
  }
  return s;
}

}  // namespace

std::string to_string(Exactness e) { return std::string(name_of(kExactnessNames, e)); }

std::string to_string(OptionKind k) { return std::string(name_of(kOptionKindNames, k)); }

MethodInfo method_info(Method m) {
  return with_entry(m, [](auto e) {
    using E = decltype(e);
    return MethodInfo{E::kMethod, E::kName, E::kSummary, E::kCapabilities, describe<E>(typename E::Options{})};
  });
}

std::vector<MethodInfo> method_infos() {
  std::vector<MethodInfo> r;
  for (Method m : all_methods()) r.push_back(method_info(m));
  return r;
}

std::string to_string(Method m) {
  const std::string_view name = name_of(std::span<const EnumName<Method>>(kMethodNames), m, "");
  if (name.empty()) throw OptionsError("unknown method enum value " + std::to_string(static_cast<int>(m)));
  return std::string(name);
}

Method parse_method(std::string_view name) {
  return parse_name<OptionsError>(std::span<const EnumName<Method>>(kMethodNames), name, "inference method",
                                  kUnknownMethodMessage);
}

std::vector<Method> all_methods() {
  return std::apply([](auto... e) { return std::vector<Method>{decltype(e)::kMethod...}; }, Entries{});
}

bool supports_map(Method m) {
  return with_entry(m, [](auto e) { return decltype(e)::kCapabilities.map; });
}
bool supports_marginals(Method m) {
  return with_entry(m, [](auto e) { return decltype(e)::kCapabilities.marginals; });
}

std::string describe_params(Method m) {
  std::string s;
  for (const OptionInfo& o : method_info(m).options) {
    std::string values;
    switch (o.kind) {
      case OptionKind::kInteger: values = "N"; break;
      case OptionKind::kReal: values = "X"; break;
      case OptionKind::kBoolean: values = "0|1"; break;
      case OptionKind::kChoice:
        for (const std::string& c : o.choices) values += (values.empty() ? "" : "|") + c;
        break;
    }
    s += (s.empty() ? "" : ", ") + o.name + "=" + values + " (" + o.default_value + ")";
  }
  return s.empty() ? "no parameters" : s;
}

SolverSpec::SolverSpec() : SolverSpec(Method::kIcm) {}

SolverSpec::SolverSpec(Method m)
    : method_(m), options_(with_entry(m, [](auto e) { return SolverOptions(typename decltype(e)::Options{}); })) {}

SolverSpec::SolverSpec(Method m, SolverOptions options) : method_(m), options_(std::move(options)) {
  const bool fits =
      with_entry(m, [&](auto e) { return std::holds_alternative<typename decltype(e)::Options>(options_); });
  if (!fits) throw OptionsError(to_string(m) + ": the options given are those of another method");
}

void SolverSpec::validate() const {
  try {
    std::visit([](const auto& o) { o.validate(); }, options_);
  } catch (const OptionsError& e) {
    throw OptionsError(to_string(method_) + ": " + e.what());
  }
}

SolverSpec parse_solver_spec(Method method, const MethodParams& params) {
  SolverSpec spec = with_entry(method, [&](auto e) {
    using E = decltype(e);
    Parser p(E::kName, params);
    typename E::Options o;
    E::bind(p, o);
    p.finish();
    return SolverSpec(method, std::move(o));
  });
  spec.validate();
  return spec;
}

SolverSpec parse_solver_spec(std::string_view name, const MethodParams& params) {
  return parse_solver_spec(parse_method(name), params);
}

SolverSpec parse_solver_spec(std::string_view text) {
  std::istringstream in{std::string(text)};
  std::string name, item;
  if (!(in >> name)) throw OptionsError("solver specification: no method name in '" + std::string(text) + "'");
  const Method m = parse_method(name);
  MethodParams params;
  while (in >> item) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw OptionsError(name + ": '" + item + "' is not of the form key=value");
    }
    if (!params.emplace(item.substr(0, eq), item.substr(eq + 1)).second) {
      throw OptionsError(name + ": parameter '" + item.substr(0, eq) + "' given twice");
    }
  }
  return parse_solver_spec(m, params);
}

MethodParams to_params(const SolverSpec& spec) {
  MethodParams p;
  for (const OptionInfo& o : with_entry(spec.method(), [&](auto e) {
         using E = decltype(e);
         return describe<E>(spec.options_as<typename E::Options>());
       })) {
    p[o.name] = o.default_value;
  }
  return p;
}

std::string to_string(const SolverSpec& spec) {
  std::string s = to_string(spec.method());
  const std::vector<OptionInfo> values = with_entry(spec.method(), [&](auto e) {
    using E = decltype(e);
    return describe<E>(spec.options_as<typename E::Options>());
  });
  for (const OptionInfo& o : values) s += " " + o.name + "=" + o.default_value;
  return s;
}

std::unique_ptr<MapSolver> make_map_solver(const SolverSpec& spec) {
  return with_entry(spec.method(), [&](auto e) -> std::unique_ptr<MapSolver> {
    using E = decltype(e);
    if constexpr (E::kCapabilities.map) {
      return std::make_unique<typename E::Solver>(spec.options_as<typename E::Options>());
    } else {
      throw OptionsError(std::string(E::kName) + " does not compute MAP assignments (use one of: " +
                         method_list([](const MethodCapabilities& c) { return c.map; }) + ")");
    }
  });
}

std::unique_ptr<MarginalSolver> make_marginal_solver(const SolverSpec& spec) {
  return with_entry(spec.method(), [&](auto e) -> std::unique_ptr<MarginalSolver> {
    using E = decltype(e);
    if constexpr (E::kCapabilities.marginals) {
      return std::make_unique<typename E::Solver>(spec.options_as<typename E::Options>());
    } else {
      throw OptionsError(std::string(E::kName) + " does not compute marginals (use one of: " +
                         method_list([](const MethodCapabilities& c) { return c.marginals; }) + ")");
    }
  });
}

std::unique_ptr<MapSolver> make_map_solver(Method m, const MethodParams& params) {
  return make_map_solver(parse_solver_spec(m, params));
}

std::unique_ptr<MarginalSolver> make_marginal_solver(Method m, const MethodParams& params) {
  return make_marginal_solver(parse_solver_spec(m, params));
}

}  // namespace pgm
