// Every method of the registry against exact enumeration over the model zoo
// of test_models.hpp. What each method must do comes from its registry
// capabilities (pgm::method_info):
//  - pairwise-only methods skip higher-order models, binary-only ones models
//    with more than two labels;
//  - exact always (brute force, junction tree): the MAP energy, marginals,
//    factor beliefs and log Z of enumeration;
//  - exact on trees (loopy BP, TRW-S): the same on forests (loopy BP's
//    sum-product marginals, factor beliefs and Bethe log Z within 1e-9; the
//    MAP of max-product and of TRW-S exact); proper distributions without NaN
//    elsewhere;
//  - exact on submodular models (graph cut): by default it refuses exactly
//    the models with a non-submodular term (checked here independently) and
//    is exact on every other binary model; with truncation it is exact when
//    it truncates nothing and otherwise claims neither convergence nor a
//    bound;
//  - a declared MAP lower bound is given and never above the optimum (unless
//    terms were truncated); a method that declares none gives none;
//  - a declared log Z is given, a declared log Z bound (mean field) is never
//    above the exact log Z; a method that declares no log Z gives none.
// Guarantees of single methods are checked by name:
//  - ICM and greedy ICM: never worse than the unary-maximum start, and a local
//    optimum with respect to every single-variable change;
//  - alpha-expansion and alpha-beta swap: never worse than their start;
//  - Gibbs (long run, models without hard zeros): marginals within five
//    standard errors of the chain's exact asymptotic variance, its
//    autocorrelation included, plus a bound on the burn-in bias
//    (gibbs_chain.hpp).

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "gibbs_chain.hpp"
#include "pgm/gibbs.hpp"
#include "pgm/methods.hpp"
#include "test_models.hpp"

namespace pgm {
namespace {

struct Config {
  Method method;
  MethodParams params;
  std::string label;
};

std::vector<Config> configs() {
  std::vector<Config> c;
  for (Method m : all_methods()) c.push_back({m, {}, to_string(m)});
  c.push_back({Method::kLoopyBp, {{"schedule", "parallel"}}, "lbp_parallel"});
  c.push_back({Method::kLoopyBp, {{"schedule", "residual"}}, "lbp_residual"});
  c.push_back({Method::kLoopyBp, {{"damping", "0.3"}}, "lbp_damped"});
  c.push_back({Method::kLoopyBp, {{"fast_path", "0"}}, "lbp_log_domain"});
  c.push_back({Method::kLoopyBp, {{"fast_path", "0"}, {"schedule", "residual"}}, "lbp_log_domain_residual"});
  c.push_back({Method::kIcm, {{"order", "random"}, {"restarts", "3"}, {"seed", "7"}}, "icm_random_restarts"});
  c.push_back({Method::kGibbs, {{"samples", "8000"}, {"seed", "3"}}, "gibbs_long"});
  c.push_back({Method::kMeanField, {{"init", "uniform"}}, "mean_field_uniform"});
  c.push_back({Method::kGraphCut, {{"non_submodular", "truncate"}}, "graph_cut_truncate"});
  return c;
}

std::vector<test::NamedModel> all_models() {
  auto a = test::model_zoo(false);
  auto b = test::model_zoo(true);
  for (auto& m : b) a.push_back(std::move(m));
  return a;
}

MethodCapabilities caps(Method m) { return method_info(m).capabilities; }

// Whether the method's results must be exact on `model`.
bool exact_on(Method m, const test::NamedModel& model) {
  const Exactness e = caps(m).exact;
  return e == Exactness::kAlways || (e == Exactness::kOnTrees && model.is_forest);
}

bool accepts(Method m, const FactorGraph& g) {
  const MethodCapabilities c = caps(m);
  if (c.pairwise_only && !g.is_pairwise()) return false;
  if (c.binary_only && g.max_cardinality() > 2) return false;
  return true;
}

// Graph cut's exactness on submodular models: the default refuses the others.
bool refuses_non_submodular(const Config& c) {
  return caps(c.method).exact == Exactness::kOnSubmodular &&
         parse_solver_spec(c.method, c.params).options_as<GraphCut::Options>().non_submodular == NonSubmodular::kReject;
}

Assignment unary_maximum(const FactorGraph& g) {
  std::vector<Eigen::ArrayXd> u;
  for (int v = 0; v < g.num_variables(); ++v) u.push_back(Eigen::ArrayXd::Zero(g.cardinality(v)));
  for (const Factor& f : g.factors()) {
    if (f.arity() == 1) u[static_cast<std::size_t>(f.scope()[0])] += f.log_table();
  }
  Assignment x;
  for (const auto& a : u) {
    int best = 0;
    for (int l = 1; l < a.size(); ++l) {
      if (a[l] > a[best]) best = l;
    }
    x.push_back(best);
  }
  return x;
}

double energy_of(const FactorGraph& g, const Assignment& x) { return -test::score_of(g, x); }

// True when every pairwise term of the binary pairwise model g is submodular
// in energy, E(0,0) + E(1,1) <= E(0,1) + E(1,0), with the terms of one pair
// of variables summed. A zero potential is an energy larger than any finite
// difference (graph_cut.hpp): the side with fewer of them is the smaller, and
// with as many on both sides the finite parts decide.
bool is_submodular(const FactorGraph& g) {
  std::map<std::pair<int, int>, Eigen::Matrix2d> terms;
  for (const Factor& f : g.factors()) {
    if (f.arity() != 2) continue;
    const int i = f.scope()[0], j = f.scope()[1];
    auto& t = terms.try_emplace({std::min(i, j), std::max(i, j)}, Eigen::Matrix2d::Zero()).first->second;
    for (int a = 0; a < 2; ++a) {
      for (int b = 0; b < 2; ++b) {
        const double e = -f.log_table()[a + 2 * b];
        if (i < j) {
          t(a, b) += e;
        } else {
          t(b, a) += e;
        }
      }
    }
  }
  for (const auto& [pair, t] : terms) {
    int hard_left = 0, hard_right = 0;
    double left = 0.0, right = 0.0;
    const auto add = [](double e, int& hard, double& finite) {
      if (std::isinf(e)) {
        ++hard;
      } else {
        finite += e;
      }
    };
    add(t(0, 0), hard_left, left);
    add(t(1, 1), hard_left, left);
    add(t(0, 1), hard_right, right);
    add(t(1, 0), hard_right, right);
    if (hard_left != hard_right) {
      if (hard_left > hard_right) return false;
      continue;
    }
    if (left > right + 1e-9 * (1.0 + std::abs(left) + std::abs(right))) return false;
  }
  return true;
}

class MapConformance : public ::testing::TestWithParam<Config> {};
class MarginalConformance : public ::testing::TestWithParam<Config> {};

TEST_P(MapConformance, AgreesWithEnumeration) {
  const Config& c = GetParam();
  const auto solver = make_map_solver(c.method, c.params);
  for (const auto& model : all_models()) {
    SCOPED_TRACE(model.name);
    if (!accepts(c.method, model.graph)) continue;
    const test::Exact ex = test::enumerate(model.graph);
    const MethodCapabilities cap = caps(c.method);
    const bool strict_cut = refuses_non_submodular(c);
    if (strict_cut && !is_submodular(model.graph)) {
      EXPECT_THROW(solver->solve(model.graph), ModelError) << "a non-submodular model was not refused";
      continue;
    }
    const MapResult r = solver->solve(model.graph);
    ASSERT_EQ(r.assignment.size(), static_cast<std::size_t>(model.graph.num_variables()));
    for (int v = 0; v < model.graph.num_variables(); ++v) {
      ASSERT_GE(r.assignment[static_cast<std::size_t>(v)], 0);
      ASSERT_LT(r.assignment[static_cast<std::size_t>(v)], model.graph.cardinality(v));
    }
    const double e = energy_of(model.graph, r.assignment);
    EXPECT_FALSE(std::isnan(r.energy));
    if (std::isfinite(e)) {
      EXPECT_NEAR(r.energy, e, 1e-9);
    } else {
      EXPECT_EQ(r.energy, e);
    }
    const bool feasible = std::isfinite(ex.min_energy);
    // On a forest, the methods exact on trees are held to feasible models
    // (on infeasible ones they only promise no NaN); exact ones to all.
    if (cap.exact == Exactness::kAlways || (exact_on(c.method, model) && feasible)) {
      if (feasible) {
        EXPECT_NEAR(e, ex.min_energy, 1e-9) << "declared exact here";
      } else {
        EXPECT_EQ(e, std::numeric_limits<double>::infinity());
      }
    } else {
      EXPECT_GE(e, ex.min_energy - 1e-9);
    }
    if (cap.lower_bound && r.truncated_terms == 0) {
      ASSERT_TRUE(r.lower_bound.has_value()) << "declares a lower bound, gives none";
      EXPECT_LE(*r.lower_bound, ex.min_energy + 1e-9) << "lower bound above the optimum";
    }
    if (!cap.lower_bound) {
      EXPECT_FALSE(r.lower_bound.has_value()) << "gives a lower bound it does not declare";
    }
    if (cap.exact == Exactness::kOnSubmodular) {
      if (r.truncated_terms == 0) {
        if (feasible) {
          EXPECT_NEAR(e, ex.min_energy, 1e-9) << "cut without truncation not exact";
        }
        EXPECT_TRUE(r.converged);
      } else {
        EXPECT_FALSE(strict_cut) << "truncated although truncation was not asked for";
        EXPECT_FALSE(r.lower_bound.has_value()) << "a bound from a truncated cut";
        EXPECT_FALSE(r.converged) << "a truncated cut claims convergence";
      }
    }
    if (c.method == Method::kAlphaExpansion || c.method == Method::kAlphaBetaSwap) {
      EXPECT_LE(e, energy_of(model.graph, unary_maximum(model.graph)) + 1e-9) << "worse than its start";
    }
    if (c.method == Method::kIcm || c.method == Method::kGreedyIcm) {
      EXPECT_LE(e, energy_of(model.graph, unary_maximum(model.graph)) + 1e-9) << "worse than its start";
      Assignment y = r.assignment;
      for (int v = 0; v < model.graph.num_variables(); ++v) {
        for (int l = 0; l < model.graph.cardinality(v); ++l) {
          y[static_cast<std::size_t>(v)] = l;
          EXPECT_GE(energy_of(model.graph, y), e - 1e-9) << "flip of variable " << v << " to " << l << " improves";
          y[static_cast<std::size_t>(v)] = r.assignment[static_cast<std::size_t>(v)];
        }
      }
      EXPECT_TRUE(r.converged);
    }
  }
}

TEST_P(MarginalConformance, AgreesWithEnumeration) {
  const Config& c = GetParam();
  const auto solver = make_marginal_solver(c.method, c.params);
  for (const auto& model : all_models()) {
    SCOPED_TRACE(model.name);
    if (!accepts(c.method, model.graph)) continue;
    const test::Exact ex = test::enumerate(model.graph);
    const MarginalResult r = solver->solve(model.graph);
    ASSERT_EQ(r.variable_beliefs.size(), static_cast<std::size_t>(model.graph.num_variables()));
    const MethodCapabilities cap = caps(c.method);
    EXPECT_EQ(r.log_z.has_value(), cap.log_z) << "log Z given against the declared capability";
    if (cap.log_z_bound) {
      ASSERT_TRUE(r.log_z.has_value());
      if (std::isfinite(ex.log_z)) {
        EXPECT_LE(*r.log_z, ex.log_z + 1e-9) << "mean-field bound above log Z";
      } else {
        EXPECT_EQ(*r.log_z, -std::numeric_limits<double>::infinity()) << "bound above log Z = -inf";
      }
    }
    if (c.label == "gibbs_long" && model.name.find("_zeros") == std::string::npos) {
      // Default burn-in, Rao-Blackwellised, the samples of the config.
      const Gibbs::Options o;
      const int samples = std::stoi(c.params.at("samples"));
      const auto errors = testing::SweepChain(model.graph).marginal_errors(o.rao_blackwell);
      for (int v = 0; v < model.graph.num_variables(); ++v) {
        const auto vi = static_cast<std::size_t>(v);
        for (Eigen::Index a = 0; a < ex.marginals[vi].size(); ++a) {
          const testing::SamplingError& e = errors[vi][static_cast<std::size_t>(a)];
          EXPECT_LE(std::abs(r.variable_beliefs[vi][a] - ex.marginals[vi][a]), e.tolerance(o.burn_in, samples))
              << "variable " << v << " label " << a << " tau " << e.tau;
        }
      }
    }
    for (const auto& b : r.variable_beliefs) {
      EXPECT_FALSE(b.isNaN().any());
      EXPECT_TRUE((b >= 0.0).all());
      EXPECT_NEAR(b.sum(), 1.0, 1e-9);
    }
    if (r.log_z) {
      EXPECT_FALSE(std::isnan(*r.log_z));
    }
    const bool feasible = std::isfinite(ex.log_z);
    if (!exact_on(c.method, model)) continue;
    ASSERT_TRUE(r.log_z.has_value());
    if (!feasible) {
      EXPECT_EQ(*r.log_z, -std::numeric_limits<double>::infinity());
      continue;
    }
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(*r.log_z, ex.log_z, 1e-9);
    for (int v = 0; v < model.graph.num_variables(); ++v) {
      EXPECT_LT((r.variable_beliefs[static_cast<std::size_t>(v)] - ex.marginals[static_cast<std::size_t>(v)])
                    .abs()
                    .maxCoeff(),
                1e-9)
          << "variable " << v;
    }
    ASSERT_EQ(r.factor_beliefs.size(), ex.factor_marginals.size());
    for (std::size_t f = 0; f < ex.factor_marginals.size(); ++f) {
      ASSERT_EQ(r.factor_beliefs[f].size(), ex.factor_marginals[f].size());
      EXPECT_LT((r.factor_beliefs[f] - ex.factor_marginals[f]).abs().maxCoeff(), 1e-9) << "factor " << f;
    }
  }
}

std::string config_name(const ::testing::TestParamInfo<Config>& i) {
  std::string s = i.param.label;
  for (char& ch : s) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return s;
}

std::vector<Config> map_configs() {
  std::vector<Config> r;
  for (auto& c : configs()) {
    if (supports_map(c.method)) r.push_back(c);
  }
  return r;
}

std::vector<Config> marginal_configs() {
  std::vector<Config> r;
  for (auto& c : configs()) {
    if (supports_marginals(c.method)) r.push_back(c);
  }
  return r;
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, MapConformance, ::testing::ValuesIn(map_configs()), config_name);
INSTANTIATE_TEST_SUITE_P(EveryMethod, MarginalConformance, ::testing::ValuesIn(marginal_configs()), config_name);

}  // namespace
}  // namespace pgm
