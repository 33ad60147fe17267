#include "pgm/junction_tree.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "pgm/brute_force.hpp"
#include "pgm/fg_format.hpp"
#include "pgm/inference_error.hpp"
#include "pgm/uai_format.hpp"

namespace pgm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::filesystem::path kReference = std::filesystem::path(CA_SHARED_DIR) / "data/pgm-reference";

// Half a unit in the last place of x printed with `digits` significant
// digits: how far a correctly rounded reference value can be from the exact
// one (0 for an exact zero).
double half_unit(double x, int digits) {
  if (x == 0.0) return 0.0;
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(x))) - (digits - 1));
}

// Random tables on the given scopes plus a unary on every variable.
// `zero_probability` of each entry being a hard zero.
FactorGraph random_model(std::mt19937& rng, const std::vector<int>& cards,
                         const std::vector<std::vector<VarIndex>>& scopes, double zero_probability) {
  FactorGraph g;
  for (int k : cards) g.add_variable(k);
  std::normal_distribution<double> value(0.0, 1.0);
  std::bernoulli_distribution zero(zero_probability);
  auto add = [&](const std::vector<VarIndex>& scope) {
    std::size_t size = 1;
    for (VarIndex v : scope) size *= static_cast<std::size_t>(g.cardinality(v));
    Eigen::ArrayXd t(static_cast<Eigen::Index>(size));
    for (Eigen::Index k = 0; k < t.size(); ++k) t[k] = zero(rng) ? -kInf : value(rng);
    g.add_factor(scope, t);
  };
  for (VarIndex v = 0; v < g.num_variables(); ++v) add({v});
  for (const auto& s : scopes) add(s);
  return g;
}

std::vector<int> random_cards(std::mt19937& rng, int n, int lo, int hi) {
  std::uniform_int_distribution<int> d(lo, hi);
  std::vector<int> c(static_cast<std::size_t>(n));
  for (int& k : c) k = d(rng);
  return c;
}

std::vector<std::vector<VarIndex>> chain(int n) {
  std::vector<std::vector<VarIndex>> s;
  for (int v = 0; v + 1 < n; ++v) s.push_back({v, v + 1});
  return s;
}

std::vector<std::vector<VarIndex>> loop(int n) {
  auto s = chain(n);
  s.push_back({n - 1, 0});
  return s;
}

std::vector<std::vector<VarIndex>> grid(int rows, int cols) {
  std::vector<std::vector<VarIndex>> s;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int v = r * cols + c;
      if (c + 1 < cols) s.push_back({v, v + 1});
      if (r + 1 < rows) s.push_back({v + cols, v});
    }
  }
  return s;
}

std::vector<std::vector<VarIndex>> higher_order(std::mt19937& rng, int n, int m) {
  std::vector<std::vector<VarIndex>> s;
  std::uniform_int_distribution<int> arity(3, 4);
  for (int f = 0; f < m; ++f) {
    std::vector<VarIndex> vars(static_cast<std::size_t>(n));
    std::iota(vars.begin(), vars.end(), 0);
    std::shuffle(vars.begin(), vars.end(), rng);
    vars.resize(static_cast<std::size_t>(arity(rng)));
    s.push_back(vars);
  }
  return s;
}

void expect_matches_brute_force(const FactorGraph& g, const JunctionTree::Options& options, const std::string& what) {
  SCOPED_TRACE(what + " / " + to_string(options.heuristic));
  const MarginalResult exact = BruteForce().solve_marginals(g);
  const MarginalResult jt = JunctionTree(options).solve_marginals(g);
  ASSERT_TRUE(jt.log_z.has_value());
  if (*exact.log_z == -kInf) {
    EXPECT_EQ(*jt.log_z, -kInf);
  } else {
    EXPECT_NEAR(*jt.log_z, *exact.log_z, 1e-9 * (1.0 + std::abs(*exact.log_z)));
    for (VarIndex v = 0; v < g.num_variables(); ++v) {
      const auto& a = exact.variable_beliefs[static_cast<std::size_t>(v)];
      const auto& b = jt.variable_beliefs[static_cast<std::size_t>(v)];
      ASSERT_EQ(a.size(), b.size());
      EXPECT_LT((a - b).abs().maxCoeff(), 1e-9) << "variable " << v;
    }
    ASSERT_EQ(jt.factor_beliefs.size(), exact.factor_beliefs.size());
    for (std::size_t f = 0; f < exact.factor_beliefs.size(); ++f) {
      EXPECT_LT((exact.factor_beliefs[f] - jt.factor_beliefs[f]).abs().maxCoeff(), 1e-9) << "factor " << f;
    }
  }
  for (const auto& b : jt.variable_beliefs) {
    EXPECT_TRUE(b.allFinite());
    EXPECT_NEAR(b.sum(), 1.0, 1e-12);
  }
  const MapResult exact_map = BruteForce().solve_map(g);
  const MapResult jt_map = JunctionTree(options).solve_map(g);
  if (exact_map.energy == kInf) {
    EXPECT_EQ(jt_map.energy, kInf);
  } else {
    EXPECT_NEAR(jt_map.energy, exact_map.energy, 1e-9 * (1.0 + std::abs(exact_map.energy)));
    EXPECT_DOUBLE_EQ(jt_map.energy, g.energy(jt_map.assignment));
  }
  EXPECT_EQ(jt_map.lower_bound, jt_map.energy);
  EXPECT_TRUE(jt_map.converged);
  EXPECT_TRUE(jt.converged);
}

std::vector<JunctionTree::Options> all_heuristics(std::mt19937& rng, int n) {
  std::vector<JunctionTree::Options> out(4);
  out[1].heuristic = EliminationHeuristic::kMinDegree;
  out[2].heuristic = EliminationHeuristic::kMinWeight;
  out[3].heuristic = EliminationHeuristic::kGiven;
  out[3].elimination_order.resize(static_cast<std::size_t>(n));
  std::iota(out[3].elimination_order.begin(), out[3].elimination_order.end(), 0);
  std::shuffle(out[3].elimination_order.begin(), out[3].elimination_order.end(), rng);
  return out;
}

void run_family(const std::string& name, int trials, std::uint32_t seed,
                const std::function<FactorGraph(std::mt19937&)>& make) {
  std::mt19937 rng(seed);
  for (int t = 0; t < trials; ++t) {
    const FactorGraph g = make(rng);
    for (const auto& o : all_heuristics(rng, g.num_variables())) {
      expect_matches_brute_force(g, o, name + " #" + std::to_string(t));
    }
  }
}

TEST(JunctionTree, IsExactOnChains) {
  run_family("chain", 5, 1,
             [](std::mt19937& rng) { return random_model(rng, random_cards(rng, 7, 1, 4), chain(7), 0.0); });
}

TEST(JunctionTree, IsExactOnLoops) {
  run_family("loop", 5, 2,
             [](std::mt19937& rng) { return random_model(rng, random_cards(rng, 8, 2, 3), loop(8), 0.0); });
}

TEST(JunctionTree, IsExactOn3x3Grids) {
  run_family("grid", 5, 3,
             [](std::mt19937& rng) { return random_model(rng, random_cards(rng, 9, 2, 3), grid(3, 3), 0.0); });
}

TEST(JunctionTree, IsExactWithHigherOrderFactors) {
  run_family("higher order", 6, 4, [](std::mt19937& rng) {
    return random_model(rng, random_cards(rng, 8, 2, 3), higher_order(rng, 8, 4), 0.0);
  });
}

TEST(JunctionTree, IsExactWithHardZeros) {
  run_family("zeros", 8, 5,
             [](std::mt19937& rng) { return random_model(rng, random_cards(rng, 9, 2, 3), grid(3, 3), 0.3); });
}

TEST(JunctionTree, IsExactWithEvidence) {
  run_family("evidence", 5, 6, [](std::mt19937& rng) {
    const auto cards = random_cards(rng, 9, 2, 3);
    const FactorGraph g = random_model(rng, cards, grid(3, 3), 0.1);
    return g.clamped({{4, 1}, {0, cards[0] - 1}});
  });
}

TEST(JunctionTree, IsExactOnForestsWithFreeAndConstantParts) {
  run_family("forest", 4, 7, [](std::mt19937& rng) {
    // Two components, a variable in no factor, cardinality-1 variables and a
    // constant factor.
    FactorGraph g = random_model(rng, {2, 3, 1, 2, 3, 2}, {{0, 1}, {1, 2}, {3, 4}, {4, 5}}, 0.0);
    g.add_variable(4);
    g.add_variable(1);
    g.add_factor({}, Eigen::ArrayXd::Constant(1, 0.7));
    return g;
  });
}

TEST(JunctionTree, ImpossibleLabelsGetExactlyZeroBelief) {
  std::mt19937 rng(8);
  const FactorGraph g = random_model(rng, {3, 3, 3}, {{0, 1}, {1, 2}}, 0.0).clamped({{1, 2}});
  const MarginalResult r = JunctionTree().solve_marginals(g);
  EXPECT_EQ(r.variable_beliefs[1][0], 0.0);
  EXPECT_EQ(r.variable_beliefs[1][1], 0.0);
  EXPECT_EQ(r.variable_beliefs[1][2], 1.0);
  for (const auto& b : r.factor_beliefs) EXPECT_TRUE((b >= 0.0).all());
  EXPECT_EQ(r.factor_beliefs[3][0], 0.0);  // the pairwise (0, 1) at x1 = 0
}

TEST(JunctionTree, ImpossibleModelsGiveMinusInfinity) {
  FactorGraph g;
  g.add_variables(3, 2);
  Eigen::MatrixXd ne(2, 2);
  ne << -kInf, 0.0, 0.0, -kInf;  // x_i != x_j
  g.add_pairwise(0, 1, ne);
  g.add_pairwise(1, 2, ne);
  g.add_pairwise(2, 0, ne);  // an odd cycle cannot be 2-coloured
  const MarginalResult r = JunctionTree().solve_marginals(g);
  EXPECT_EQ(*r.log_z, -kInf);
  for (const auto& b : r.variable_beliefs) EXPECT_TRUE(b.allFinite());
  EXPECT_EQ(JunctionTree().solve_map(g).energy, kInf);
}

// Every variable's cliques form a connected subtree, and every factor's scope
// lies in its clique.
void expect_valid_tree(const FactorGraph& g, const JunctionTreeStructure& s) {
  const std::size_t m = s.cliques.size();
  for (VarIndex v = 0; v < g.num_variables(); ++v) {
    // Cliques containing v whose parent does not contain v: exactly one.
    int tops = 0;
    for (std::size_t q = 0; q < m; ++q) {
      const auto& c = s.cliques[q];
      if (!std::binary_search(c.begin(), c.end(), v)) continue;
      const int p = s.parent[q];
      const bool parent_has = p >= 0 && std::binary_search(s.cliques[static_cast<std::size_t>(p)].begin(),
                                                           s.cliques[static_cast<std::size_t>(p)].end(), v);
      if (!parent_has) ++tops;
    }
    EXPECT_EQ(tops, 1) << "variable " << v;
  }
  for (FactorIndex f = 0; f < g.num_factors(); ++f) {
    const int q = s.factor_clique[static_cast<std::size_t>(f)];
    for (VarIndex v : g.factor(f).scope()) {
      const auto& c = s.cliques[static_cast<std::size_t>(q)];
      EXPECT_TRUE(std::binary_search(c.begin(), c.end(), v));
    }
  }
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = 0; b < m; ++b) {
      if (a == b) continue;
      EXPECT_FALSE(std::includes(s.cliques[b].begin(), s.cliques[b].end(), s.cliques[a].begin(), s.cliques[a].end()))
          << "clique " << a << " inside clique " << b;
    }
  }
}

// Weight of a maximum spanning forest of the clique graph (Kruskal), weights =
// separator sizes.
int max_spanning_weight(const JunctionTreeStructure& s) {
  struct Edge {
    int w;
    std::size_t a, b;
  };
  std::vector<Edge> edges;
  for (std::size_t a = 0; a < s.cliques.size(); ++a) {
    for (std::size_t b = a + 1; b < s.cliques.size(); ++b) {
      std::vector<VarIndex> sep;
      std::set_intersection(s.cliques[a].begin(), s.cliques[a].end(), s.cliques[b].begin(), s.cliques[b].end(),
                            std::back_inserter(sep));
      if (!sep.empty()) edges.push_back({static_cast<int>(sep.size()), a, b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.w > y.w; });
  std::vector<std::size_t> root(s.cliques.size());
  std::iota(root.begin(), root.end(), 0);
  std::function<std::size_t(std::size_t)> find = [&](std::size_t x) {
    return root[x] == x ? x : root[x] = find(root[x]);
  };
  int total = 0;
  for (const Edge& e : edges) {
    const std::size_t ra = find(e.a), rb = find(e.b);
    if (ra != rb) {
      root[ra] = rb;
      total += e.w;
    }
  }
  return total;
}

TEST(JunctionTree, BuildsAMaximumSpanningTreeWithRunningIntersection) {
  std::mt19937 rng(11);
  for (int t = 0; t < 10; ++t) {
    const FactorGraph g = random_model(rng, random_cards(rng, 10, 2, 3), higher_order(rng, 10, 5), 0.0);
    for (const auto& o : all_heuristics(rng, g.num_variables())) {
      const JunctionTreeStructure s = JunctionTree(o).structure(g);
      expect_valid_tree(g, s);
      int weight = 0;
      for (const auto& sep : s.separators) weight += static_cast<int>(sep.size());
      EXPECT_EQ(weight, max_spanning_weight(s));
    }
  }
}

TEST(JunctionTree, MinFillFindsTheTreewidthOfGridsAndChains) {
  std::mt19937 rng(1);
  const FactorGraph g = random_model(rng, std::vector<int>(9, 2), grid(3, 3), 0.0);
  EXPECT_EQ(JunctionTree().structure(g).width(), 3);
  const FactorGraph c = random_model(rng, std::vector<int>(9, 2), chain(9), 0.0);
  EXPECT_EQ(JunctionTree().structure(c).width(), 1);
}

TEST(JunctionTree, RefusesCliquesAboveTheWidthLimitBeforeAllocating) {
  std::mt19937 rng(2);
  const FactorGraph g = random_model(rng, std::vector<int>(36, 2), grid(6, 6), 0.0);
  JunctionTree::Options o;
  o.max_clique_states = 16;
  EXPECT_THROW(JunctionTree(o).structure(g), InferenceError);
  EXPECT_THROW(JunctionTree(o).solve_marginals(g), InferenceError);
  EXPECT_THROW(JunctionTree(o).solve_map(g), InferenceError);
  try {
    JunctionTree(o).solve_map(g);
  } catch (const InferenceError& e) {
    EXPECT_NE(std::string(e.what()).find("max_clique_states"), std::string::npos) << e.what();
  }
  // A 40x40 binary grid needs cliques of about 2^40 states.
  FactorGraph huge = random_model(rng, std::vector<int>(1600, 2), grid(40, 40), 0.0);
  EXPECT_THROW(JunctionTree().solve_marginals(huge), InferenceError);
}

TEST(JunctionTree, RefusesByMemoryNamingTheWidthTheCliqueAndTheMemoryNeeded) {
  std::mt19937 rng(3);
  const FactorGraph g = random_model(rng, std::vector<int>(36, 2), grid(6, 6), 0.0);
  JunctionTree::Options o;
  const JunctionTreeStructure s = JunctionTree(o).structure(g);
  o.max_memory_bytes = s.table_bytes() - 1;
  try {
    JunctionTree(o).solve_marginals(g);
    ADD_FAILURE() << "no refusal with a limit one byte below the tables";
  } catch (const InferenceError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("width " + std::to_string(s.width())), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(s.largest_clique_states) + " states"), std::string::npos) << what;
    EXPECT_NE(what.find("GiB"), std::string::npos) << what;
    EXPECT_NE(what.find("max_memory_bytes"), std::string::npos) << what;
  }
  o.max_memory_bytes = s.table_bytes();
  EXPECT_NO_THROW(JunctionTree(o).solve_marginals(g));
  // The default limit is a share of the physical memory; a 40x40 grid is far beyond it.
  EXPECT_EQ(JunctionTree::Options{}.memory_limit(),
            static_cast<std::uint64_t>(kDefaultMemoryFraction * static_cast<double>(physical_memory_bytes())));
  FactorGraph huge = random_model(rng, std::vector<int>(1600, 2), grid(40, 40), 0.0);
  try {
    JunctionTree().structure(huge);
    ADD_FAILURE() << "a 40x40 grid was accepted";
  } catch (const InferenceError& e) {
    EXPECT_NE(std::string(e.what()).find("memory"), std::string::npos) << e.what();
  }
}

TEST(JunctionTree, SolvesCliquesAboveTwoToThe24StatesByDefault) {
  // Three variables of 260 labels, pairwise coupled: one clique of 17.6e6
  // states, above the former fixed default of 2^24. Exact answers by direct
  // summation.
  const int k = 260;
  std::mt19937 rng(4);
  std::normal_distribution<double> nd(0.0, 1.0);
  FactorGraph g;
  g.add_variables(3, k);
  std::vector<Eigen::MatrixXd> t(3, Eigen::MatrixXd(k, k));
  for (auto& m : t) m = Eigen::MatrixXd::NullaryExpr(k, k, [&] { return nd(rng); });
  g.add_pairwise(0, 1, t[0]);
  g.add_pairwise(1, 2, t[1]);
  g.add_pairwise(0, 2, t[2]);
  double top = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      for (int c = 0; c < k; ++c) top = std::max(top, t[0](a, b) + t[1](b, c) + t[2](a, c));
  double z = 0.0;
  Eigen::ArrayXd m0 = Eigen::ArrayXd::Zero(k);
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      for (int c = 0; c < k; ++c) m0[a] += std::exp(t[0](a, b) + t[1](b, c) + t[2](a, c) - top);
  z = m0.sum();
  JunctionTree::Options o;
  o.factor_beliefs = false;
  const MarginalResult r = JunctionTree(o).solve_marginals(g);
  EXPECT_NEAR(*r.log_z, top + std::log(z), 1e-9 * std::abs(top + std::log(z)));
  EXPECT_LT((r.variable_beliefs[0] - m0 / z).abs().maxCoeff(), 1e-12);
  const MapResult map = JunctionTree().solve_map(g);
  EXPECT_NEAR(map.energy, -top, 1e-9);
}

TEST(JunctionTree, ValidatesOptions) {
  JunctionTree::Options given;
  given.heuristic = EliminationHeuristic::kGiven;
  given.elimination_order = {0, 0};
  FactorGraph g;
  g.add_variables(2, 2);
  EXPECT_THROW(JunctionTree(given).structure(g), OptionsError);
  EXPECT_EQ(parse_elimination_heuristic("min_degree"), EliminationHeuristic::kMinDegree);
  EXPECT_THROW(parse_elimination_heuristic("fastest"), OptionsError);
}

TEST(JunctionTreeReference, MatchesTheUaiCompetitionSolutions) {
  for (const std::string name : {"CSP_12.uai", "DBN_11.uai"}) {
    SCOPED_TRACE(name);
    const auto path = kReference / name;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "reference data not found at " << kReference;
    const UaiModel m = read_uai(path);
    const Evidence e = read_uai_evidence(path.string() + ".evid", m.graph);
    const FactorGraph g = m.graph.clamped(e);
    const UaiSolution mar = read_uai_solution(path.string() + ".MAR", &g);
    const UaiSolution pr = read_uai_solution(path.string() + ".PR");
    JunctionTree::Options o;
    o.factor_beliefs = false;
    const MarginalResult r = JunctionTree(o).solve_marginals(g);
    // The reference files carry 6 significant digits: exact values are within
    // half a unit of their last digit (plus our round-off).
    EXPECT_NEAR(*r.log_z / std::log(10.0), pr.log10_z, half_unit(pr.log10_z, 6) + 1e-12);
    for (VarIndex v = 0; v < g.num_variables(); ++v) {
      const auto vi = static_cast<std::size_t>(v);
      for (Eigen::Index a = 0; a < mar.marginals[vi].size(); ++a) {
        EXPECT_NEAR(r.variable_beliefs[vi][a], mar.marginals[vi][a], half_unit(mar.marginals[vi][a], 6) + 1e-12)
            << "variable " << v << " label " << a;
      }
    }
  }
}

TEST(JunctionTreeReference, MatchesTheLibdaiExactMarginals) {
  const auto path = kReference / "testfast.fg";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "reference data not found at " << kReference;
  const LabelledGraph m = read_fg(path);
  const MarginalResult r = JunctionTree().solve_marginals(m.graph);
  std::ifstream out(kReference / "testfast.out");
  std::string line;
  std::getline(out, line);
  while (std::getline(out, line) && line.rfind("EXACT", 0) != 0) {}
  int checked = 0;
  while (std::getline(out, line) && line.rfind("# ({x", 0) == 0) {
    // "# ({x3}, (3.049e-01, 6.951e-01))"
    const auto close = line.find('}');
    const int label = std::stoi(line.substr(5, close - 5));
    const auto open = line.find("(", close);
    const double p0 = std::stod(line.substr(open + 1));
    const double p1 = std::stod(line.substr(line.find(',', open) + 1));
    const auto it = std::find(m.labels.begin(), m.labels.end(), label);
    ASSERT_NE(it, m.labels.end());
    const auto& b = r.variable_beliefs[static_cast<std::size_t>(it - m.labels.begin())];
    // libDAI prints 4 significant digits.
    EXPECT_NEAR(b[0], p0, half_unit(p0, 4) + 1e-12) << "x" << label;
    EXPECT_NEAR(b[1], p1, half_unit(p1, 4) + 1e-12) << "x" << label;
    ++checked;
  }
  EXPECT_EQ(checked, 16);
  expect_matches_brute_force(m.graph, {}, "testfast.fg");
}

TEST(JunctionTreeReference, AgreesWithBruteForceOnTheHigherOrderGraph) {
  const auto path = kReference / "hoi1.fg";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "reference data not found at " << kReference;
  const LabelledGraph m = read_fg(path);
  std::mt19937 rng(5);
  for (const auto& o : all_heuristics(rng, m.graph.num_variables())) {
    expect_matches_brute_force(m.graph, o, "hoi1.fg");
  }
}

}  // namespace
}  // namespace pgm
