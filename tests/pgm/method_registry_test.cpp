// The method registry (pgm/methods.hpp): every method has an entry, every
// option parses its own default printed back, errors name the method and the
// option, the defaults are those of the Options structs, and the declared
// capabilities agree with what the solvers do.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/methods.hpp"
#include "test_models.hpp"

namespace pgm {
namespace {

// The message of the OptionsError `f` throws; fails the test when it throws
// none.
template <class F>
std::string options_error(F&& f) {
  try {
    f();
  } catch (const OptionsError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no OptionsError";
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

test::ModelSpec spec_of(std::uint64_t seed, int labels) {
  test::ModelSpec s;
  s.seed = seed;
  s.labels = labels;
  return s;
}

// A binary 2x3 grid whose pairwise terms all favour equal labels
// (submodular): graph cut takes it.
FactorGraph attractive_binary_grid() {
  FactorGraph g;
  g.add_variables(6, 2);
  for (int v = 0; v < 6; ++v) g.add_unary(v, Eigen::ArrayXd::LinSpaced(2, 0.1 * v, -0.2 * v + 0.3));
  const std::vector<std::pair<int, int>> edges = {{0, 1}, {1, 2}, {3, 4}, {4, 5}, {0, 3}, {1, 4}, {2, 5}};
  for (std::size_t e = 0; e < edges.size(); ++e) {
    Eigen::MatrixXd t = Eigen::MatrixXd::Zero(2, 2);
    t(0, 0) = t(1, 1) = 0.2 + 0.1 * static_cast<double>(e);
    g.add_pairwise(edges[e].first, edges[e].second, t);
  }
  return g;
}

TEST(MethodRegistry, HasOneEntryPerMethodUnderItsName) {
  std::set<std::string> names;
  for (Method m : all_methods()) {
    const MethodInfo info = method_info(m);
    EXPECT_EQ(info.method, m);
    EXPECT_EQ(info.name, to_string(m));
    EXPECT_EQ(parse_method(info.name), m);
    EXPECT_FALSE(info.summary.empty()) << info.name;
    EXPECT_TRUE(names.insert(info.name).second) << info.name << " registered twice";
    EXPECT_EQ(info.capabilities.map, supports_map(m));
    EXPECT_EQ(info.capabilities.marginals, supports_marginals(m));
    std::set<std::string> options;
    for (const OptionInfo& o : info.options) {
      EXPECT_TRUE(options.insert(o.name).second) << info.name << ": option " << o.name << " twice";
      EXPECT_FALSE(o.help.empty()) << info.name << ": " << o.name;
      EXPECT_TRUE(contains(describe_params(m), o.name + "=")) << describe_params(m);
      if (o.kind == OptionKind::kChoice) {
        EXPECT_NE(std::find(o.choices.begin(), o.choices.end(), o.default_value), o.choices.end())
            << info.name << ": default " << o.default_value << " of " << o.name << " is not a choice";
      } else {
        EXPECT_TRUE(o.choices.empty());
      }
    }
  }
  EXPECT_EQ(method_infos().size(), all_methods().size());
  EXPECT_EQ(names.size(), 11u);
}

TEST(MethodRegistry, ReadsTheDefaultsFromTheOptionsStructs) {
  const auto default_of = [](Method m, const std::string& option) {
    for (const OptionInfo& o : method_info(m).options) {
      if (o.name == option) return o.default_value;
    }
    ADD_FAILURE() << to_string(m) << " has no option " << option;
    return std::string();
  };
  EXPECT_EQ(default_of(Method::kIcm, "max_sweeps"), std::to_string(IcmOptions{}.max_sweeps));
  EXPECT_EQ(default_of(Method::kIcm, "order"), to_string(IcmOptions{}.order));
  EXPECT_EQ(default_of(Method::kGreedyIcm, "max_steps"), std::to_string(GreedyIcmOptions{}.max_steps));
  EXPECT_EQ(default_of(Method::kBruteForce, "max_states"), std::to_string(BruteForceOptions{}.max_states));
  EXPECT_EQ(std::stod(default_of(Method::kLoopyBp, "tol")), LoopyBpOptions{}.tolerance);
  EXPECT_EQ(default_of(Method::kLoopyBp, "fast_path"), LoopyBpOptions{}.pairwise_fast_path ? "1" : "0");
  EXPECT_EQ(default_of(Method::kLoopyBp, "semiring"), "auto");
  EXPECT_EQ(default_of(Method::kTrwS, "max_iter"), std::to_string(TrwS::Options{}.max_iterations));
  EXPECT_EQ(default_of(Method::kGraphCut, "non_submodular"), to_string(GraphCut::Options{}.non_submodular));
  EXPECT_EQ(default_of(Method::kAlphaExpansion, "non_submodular"), to_string(MoveMakingOptions{}.non_submodular));
  EXPECT_EQ(default_of(Method::kGibbs, "samples"), std::to_string(Gibbs::Options{}.num_samples));
  EXPECT_EQ(default_of(Method::kMeanField, "init"), to_string(MeanField::Options{}.init));
  EXPECT_EQ(default_of(Method::kJunctionTree, "max_memory_mib"), "0");
}

TEST(MethodRegistry, EveryOptionParsesItsOwnDefaultPrintedBack) {
  for (Method m : all_methods()) {
    const MethodInfo info = method_info(m);
    const SolverSpec defaults(m);
    EXPECT_EQ(to_string(parse_solver_spec(info.name, {})), to_string(defaults));
    for (const OptionInfo& o : info.options) {
      SCOPED_TRACE(info.name + " " + o.name + "=" + o.default_value);
      const SolverSpec s = parse_solver_spec(info.name, {{o.name, o.default_value}});
      EXPECT_EQ(to_params(s).at(o.name), o.default_value);
      EXPECT_EQ(to_string(s), to_string(defaults));
    }
    // The printed form holds every option and parses back to itself.
    const std::string text = to_string(defaults);
    for (const OptionInfo& o : info.options) {
      EXPECT_TRUE(contains(text, " " + o.name + "=" + o.default_value));
    }
    EXPECT_EQ(to_string(parse_solver_spec(text)), text);
  }
}

TEST(MethodRegistry, ParsesAndPrintsValuesOtherThanTheDefaults) {
  const SolverSpec s = parse_solver_spec("lbp", {{"schedule", "residual"}, {"damping", "0.25"}, {"semiring", "max"}});
  EXPECT_EQ(s.method(), Method::kLoopyBp);
  const LoopyBpOptions& o = s.options_as<LoopyBpOptions>();
  EXPECT_EQ(o.schedule, BpSchedule::kResidual);
  EXPECT_EQ(o.damping, 0.25);
  ASSERT_TRUE(o.semiring.has_value());
  EXPECT_EQ(*o.semiring, BpSemiring::kMaxProduct);
  EXPECT_EQ(o.max_iterations, LoopyBpOptions{}.max_iterations);
  EXPECT_EQ(to_string(parse_solver_spec(to_string(s))), to_string(s));
  EXPECT_TRUE(contains(to_string(s), " semiring=max "));

  const SolverSpec jt = parse_solver_spec("junction-tree", {{"max_memory_mib", "3"}});
  EXPECT_EQ(jt.options_as<JunctionTreeOptions>().max_memory_bytes, std::uint64_t{3} << 20);
  EXPECT_EQ(to_params(jt).at("max_memory_mib"), "3");

  const SolverSpec icm = parse_solver_spec("icm max_sweeps=7 restarts=2 order=random");
  EXPECT_EQ(icm.options_as<IcmOptions>().max_sweeps, 7);
  EXPECT_EQ(icm.options_as<IcmOptions>().restarts, 2);
  EXPECT_EQ(icm.options_as<IcmOptions>().order, IcmOrder::kRandom);
  EXPECT_TRUE(parse_solver_spec("gibbs", {{"rao_blackwell", "false"}}).options_as<Gibbs::Options>().rao_blackwell ==
              false);
}

TEST(MethodRegistry, ErrorsNameTheMethodAndTheOption) {
  std::string e = options_error([] { parse_solver_spec("icm", {{"max_sweps", "3"}}); });
  EXPECT_TRUE(contains(e, "icm") && contains(e, "'max_sweps'") && contains(e, "max_sweeps")) << e;
  for (Method m : all_methods()) {
    const MethodInfo info = method_info(m);
    e = options_error([&] { parse_solver_spec(info.name, {{"no_such_option", "1"}}); });
    EXPECT_TRUE(contains(e, info.name + ": ") && contains(e, "'no_such_option'")) << e;
    for (const OptionInfo& o : info.options) {
      // A value of no kind: not a number, not a boolean, not a choice.
      e = options_error([&] { parse_solver_spec(info.name, {{o.name, "x7?"}}); });
      EXPECT_TRUE(contains(e, info.name + ": ") && contains(e, "'" + o.name + "'") && contains(e, "'x7?'")) << e;
    }
  }
  e = options_error([] { parse_solver_spec("lbp", {{"max_iter", "1e3"}}); });
  EXPECT_TRUE(contains(e, "lbp: ") && contains(e, "'max_iter'") && contains(e, "integer")) << e;
  e = options_error([] { parse_solver_spec("gibbs", {{"seed", "-1"}}); });
  EXPECT_TRUE(contains(e, "gibbs: ") && contains(e, "'seed'")) << e;
  // Values of the right kind that the Options reject name the field, after the method.
  e = options_error([] { parse_solver_spec("lbp", {{"damping", "1.5"}}); });
  EXPECT_TRUE(contains(e, "lbp: ") && contains(e, "damping")) << e;
  e = options_error([] { parse_solver_spec("icm", {{"start", "given"}}); });
  EXPECT_TRUE(contains(e, "icm: ") && contains(e, "'start'") && contains(e, "unary, random")) << e;
  e = options_error([] { parse_solver_spec("belief-propagation", {}); });
  EXPECT_TRUE(contains(e, "'belief-propagation'") && contains(e, "lbp")) << e;
  e = options_error([] { parse_solver_spec("icm max_sweeps"); });
  EXPECT_TRUE(contains(e, "icm") && contains(e, "max_sweeps")) << e;
  EXPECT_THROW(SolverSpec(Method::kIcm, SolverOptions(LoopyBpOptions{})), OptionsError);
}

// A small loopy model (a 3x3 grid) and a tree, up to 3 labels, and the same
// with binary labels; one model with a factor of three variables.
struct Models {
  FactorGraph grid = test::grid(3, 3, spec_of(11, 3));
  FactorGraph tree = test::random_tree(6, spec_of(12, 3));
  FactorGraph binary = attractive_binary_grid();
  FactorGraph higher = test::higher_order(5, false, spec_of(14, 2));
};

TEST(MethodRegistry, CapabilitiesAgreeWithWhatTheSolversDo) {
  const Models models;
  ASSERT_FALSE(models.higher.is_pairwise());
  ASSERT_LE(models.binary.max_cardinality(), 2);
  for (Method m : all_methods()) {
    const MethodInfo info = method_info(m);
    const MethodCapabilities& c = info.capabilities;
    SCOPED_TRACE(info.name);
    const SolverSpec spec(m);
    if (!c.map) {
      EXPECT_THROW(make_map_solver(spec), OptionsError);
    }
    if (!c.marginals) {
      const std::string e = options_error([&] { make_marginal_solver(spec); });
      EXPECT_TRUE(contains(e, info.name) && contains(e, "marginals")) << e;
      EXPECT_THROW(make_marginal_solver(m), OptionsError);
    }
    const FactorGraph& general = c.binary_only ? models.binary : models.grid;
    if (c.map) {
      const auto solver = make_map_solver(spec);
      const MapResult r = solver->solve(general);
      ASSERT_EQ(r.assignment.size(), static_cast<std::size_t>(general.num_variables()));
      const test::Exact ex = test::enumerate(general);
      if (c.lower_bound && r.truncated_terms == 0) {
        ASSERT_TRUE(r.lower_bound.has_value()) << "declares a lower bound, gives none";
        EXPECT_LE(*r.lower_bound, ex.min_energy + 1e-9);
      }
      if (!c.lower_bound) {
        EXPECT_FALSE(r.lower_bound.has_value()) << "gives a lower bound it does not declare";
      }
      if (c.exact == Exactness::kAlways) {
        EXPECT_NEAR(r.energy, ex.min_energy, 1e-9);
      }
      if (c.exact == Exactness::kOnTrees && !c.binary_only) {
        EXPECT_NEAR(solver->solve(models.tree).energy, test::enumerate(models.tree).min_energy, 1e-9);
      }
      if (c.pairwise_only) {
        EXPECT_THROW(solver->solve(models.higher), ModelError) << "declared pairwise-only, takes a ternary factor";
      } else {
        EXPECT_NO_THROW(solver->solve(models.higher));
      }
      if (c.binary_only) {
        EXPECT_THROW(solver->solve(models.grid), ModelError) << "declared binary-only, takes 3 labels";
      }
    }
    if (c.marginals) {
      const auto solver = make_marginal_solver(spec);
      const MarginalResult r = solver->solve(general);
      ASSERT_EQ(r.variable_beliefs.size(), static_cast<std::size_t>(general.num_variables()));
      for (const auto& b : r.variable_beliefs) {
        EXPECT_NEAR(b.sum(), 1.0, 1e-9);
      }
      EXPECT_EQ(r.log_z.has_value(), c.log_z);
      const test::Exact ex = test::enumerate(general);
      if (c.log_z_bound) {
        ASSERT_TRUE(r.log_z.has_value());
        EXPECT_LE(*r.log_z, ex.log_z + 1e-9);
      }
      if (c.exact == Exactness::kAlways) {
        ASSERT_TRUE(r.log_z.has_value());
        EXPECT_NEAR(*r.log_z, ex.log_z, 1e-9);
      }
      if (c.exact == Exactness::kOnTrees) {
        const MarginalResult t = solver->solve(models.tree);
        ASSERT_TRUE(t.log_z.has_value());
        EXPECT_NEAR(*t.log_z, test::enumerate(models.tree).log_z, 1e-9);
      }
      if (c.pairwise_only) {
        EXPECT_THROW(solver->solve(models.higher), ModelError);
      } else {
        EXPECT_NO_THROW(solver->solve(models.higher));
      }
    }
  }
}

TEST(MethodRegistry, MakesTheSolverTheSpecDescribes) {
  const FactorGraph g = test::grid(3, 3, spec_of(21, 3));
  // One sweep of ICM from the unary maximum against the default limit: the
  // option reaches the solver.
  const MapResult one = make_map_solver(parse_solver_spec("icm", {{"max_sweeps", "1"}}))->solve(g);
  EXPECT_EQ(one.iterations, 1);
  const MarginalResult lbp = make_marginal_solver(parse_solver_spec("lbp", {{"max_iter", "2"}}))->solve(g);
  EXPECT_LE(lbp.iterations, 2);
  // The old entry points give the same solver as the spec.
  const MapResult a = make_map_solver(Method::kIcm, {{"order", "random"}, {"seed", "5"}})->solve(g);
  const MapResult b = make_map_solver(parse_solver_spec("icm order=random seed=5"))->solve(g);
  EXPECT_EQ(a.assignment, b.assignment);
}

}  // namespace
}  // namespace pgm
