// The pairwise model built directly (reset, mutable_unary, add_edge,
// finalize) against the same factors through from(FactorGraph), reuse of the
// storage across builds, the builder's errors, and to_factor_graph().

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/factor_graph.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A random pairwise factor list: per variable 0 to 2 unary factors, edges in
// random orientation with some pairs repeated (either way round), some hard
// zeros, constants.
struct Term {
  std::vector<VarIndex> scope;
  std::vector<double> table;
};

struct RandomModel {
  std::vector<int> cardinalities;
  std::vector<Term> terms;
};

RandomModel random_model(int n, int edges, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> card(1, 4);
  std::uniform_int_distribution<int> var(0, n - 1);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  RandomModel m;
  for (int v = 0; v < n; ++v) m.cardinalities.push_back(card(rng));
  auto table = [&](std::size_t size) {
    std::vector<double> t(size);
    for (double& x : t) x = ud(rng) < 0.1 ? -kInf : nd(rng);
    return t;
  };
  std::vector<std::pair<VarIndex, VarIndex>> added;
  for (int k = 0; k < edges; ++k) {
    VarIndex i = 0, j = 0;
    if (!added.empty() && ud(rng) < 0.25) {
      std::tie(i, j) = added[std::uniform_int_distribution<std::size_t>(0, added.size() - 1)(rng)];
      if (ud(rng) < 0.5) std::swap(i, j);
    } else {
      do {
        i = var(rng);
        j = var(rng);
      } while (i == j);
    }
    added.emplace_back(i, j);
    const auto size = static_cast<std::size_t>(m.cardinalities[static_cast<std::size_t>(i)]) *
                      static_cast<std::size_t>(m.cardinalities[static_cast<std::size_t>(j)]);
    m.terms.push_back({{i, j}, table(size)});
    if (ud(rng) < 0.3) {
      const VarIndex v = var(rng);
      m.terms.push_back({{v}, table(static_cast<std::size_t>(m.cardinalities[static_cast<std::size_t>(v)]))});
    }
    if (ud(rng) < 0.05) m.terms.push_back({{}, {nd(rng)}});
  }
  return m;
}

FactorGraph as_graph(const RandomModel& r) {
  FactorGraph g;
  for (int k : r.cardinalities) g.add_variable(k);
  for (const Term& t : r.terms) {
    g.add_factor(t.scope, Eigen::Map<const Eigen::ArrayXd>(t.table.data(), static_cast<Eigen::Index>(t.table.size())));
  }
  return g;
}

void build(const RandomModel& r, PairwiseModel& m) {
  m.reset(r.cardinalities);
  for (const Term& t : r.terms) {
    if (t.scope.empty()) {
      m.add_constant(t.table[0]);
    } else if (t.scope.size() == 1) {
      const auto u = m.mutable_unary(t.scope[0]);
      for (std::size_t a = 0; a < u.size(); ++a) u[a] += t.table[a];
    } else {
      const auto p = m.add_edge(t.scope[0], t.scope[1]);
      ASSERT_EQ(p.size(), t.table.size());
      for (std::size_t k = 0; k < p.size(); ++k) p[k] = t.table[k];
    }
  }
  m.finalize();
}

// Bit for bit: every accessor and the log-score of random assignments.
void expect_identical(const PairwiseModel& a, const PairwiseModel& b, std::uint64_t seed) {
  ASSERT_EQ(a.num_variables(), b.num_variables());
  ASSERT_EQ(a.num_edges(), b.num_edges());
  EXPECT_EQ(a.cardinalities(), b.cardinalities());
  EXPECT_EQ(a.max_cardinality(), b.max_cardinality());
  EXPECT_EQ(a.constant(), b.constant());
  for (VarIndex v = 0; v < a.num_variables(); ++v) {
    const auto ua = a.unary(v), ub = b.unary(v);
    ASSERT_EQ(ua.size(), ub.size());
    for (std::size_t k = 0; k < ua.size(); ++k) EXPECT_EQ(ua[k], ub[k]) << "variable " << v << ", label " << k;
    const auto ia = a.incident(v), ib = b.incident(v);
    ASSERT_EQ(ia.size(), ib.size()) << "variable " << v;
    for (std::size_t k = 0; k < ia.size(); ++k) {
      EXPECT_EQ(ia[k].edge, ib[k].edge);
      EXPECT_EQ(ia[k].other, ib[k].other);
      EXPECT_EQ(ia[k].is_first, ib[k].is_first);
      EXPECT_EQ(ia[k].table, ib[k].table);
    }
  }
  for (int e = 0; e < a.num_edges(); ++e) {
    const auto& ea = a.edges()[static_cast<std::size_t>(e)];
    const auto& eb = b.edges()[static_cast<std::size_t>(e)];
    EXPECT_EQ(ea.i, eb.i);
    EXPECT_EQ(ea.j, eb.j);
    EXPECT_EQ(ea.offset, eb.offset);
  }
  EXPECT_EQ(a.pairwise(), b.pairwise());
  EXPECT_EQ(a.oriented_pairwise(), b.oriented_pairwise());
  std::mt19937_64 rng(seed);
  for (int s = 0; s < 20; ++s) {
    Assignment x;
    for (int k : a.cardinalities()) x.push_back(std::uniform_int_distribution<int>(0, k - 1)(rng));
    const double la = a.log_score(x), lb = b.log_score(x);
    if (std::isnan(la) || std::isnan(lb)) {
      ADD_FAILURE() << "NaN log-score";
    } else {
      EXPECT_EQ(la, lb);
    }
  }
}

TEST(PairwiseModelBuilder, GivesWhatFromGivesForTheSameFactors) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    const RandomModel r = random_model(12, 30, seed);
    PairwiseModel built;
    build(r, built);
    const FactorGraph g = as_graph(r);
    const PairwiseModel from = PairwiseModel::from(g);
    expect_identical(built, from, seed);
    // Parallel edges are merged, so the log-score is the graph's.
    std::mt19937_64 rng(seed);
    for (int s = 0; s < 20; ++s) {
      Assignment x;
      for (int k : r.cardinalities) x.push_back(std::uniform_int_distribution<int>(0, k - 1)(rng));
      const double lg = g.log_score(x), lm = built.log_score(x);
      if (std::isinf(lg)) {
        EXPECT_EQ(lm, lg);
      } else {
        EXPECT_NEAR(lm, lg, 1e-12 * (1.0 + std::abs(lg)));
      }
    }
  }
}

TEST(PairwiseModelBuilder, SumsParallelEdgesIntoTheFirstInItsOrientation) {
  PairwiseModel m;
  const std::vector<int> card{2, 3};
  m.reset(card);
  auto a = m.add_edge(0, 1);
  for (std::size_t k = 0; k < a.size(); ++k) a[k] = static_cast<double>(k);  // (x, y) at x + 2 y
  auto b = m.add_edge(1, 0);
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = 10.0 * static_cast<double>(k);  // (y, x) at y + 3 x
  m.finalize();
  ASSERT_EQ(m.num_edges(), 1);
  EXPECT_EQ(m.edges()[0].i, 0);
  for (int x = 0; x < 2; ++x) {
    for (int y = 0; y < 3; ++y) EXPECT_EQ(m.edge_value(0, x, y), (x + 2 * y) + 10.0 * (y + 3 * x));
  }
  ASSERT_EQ(m.incident(1).size(), 1u);
  EXPECT_FALSE(m.incident(1)[0].is_first);
}

TEST(PairwiseModelBuilder, ReusesItsStorageAcrossBuildsOfDifferentSizes) {
  const RandomModel big = random_model(40, 120, 7);
  const RandomModel small = random_model(5, 8, 8);
  PairwiseModel m;
  build(big, m);
  expect_identical(m, PairwiseModel::from(as_graph(big)), 1);
  const double* pairwise = m.pairwise().data();
  const double* oriented = m.oriented_pairwise().data();
  const PairwiseModel::Edge* edges = m.edges().data();
  build(small, m);
  expect_identical(m, PairwiseModel::from(as_graph(small)), 2);
  build(big, m);
  expect_identical(m, PairwiseModel::from(as_graph(big)), 3);
  // A model no larger than one built before allocates nothing.
  EXPECT_EQ(m.pairwise().data(), pairwise);
  EXPECT_EQ(m.oriented_pairwise().data(), oriented);
  EXPECT_EQ(m.edges().data(), edges);
  // An empty model.
  m.reset(std::vector<int>{});
  m.finalize();
  EXPECT_EQ(m.num_variables(), 0);
  EXPECT_EQ(m.num_edges(), 0);
  EXPECT_EQ(m.log_score({}), 0.0);
}

TEST(PairwiseModelBuilder, RejectsBadCardinalitiesEdgesAndValues) {
  PairwiseModel m;
  EXPECT_THROW(m.reset(std::vector<int>{2, 0, 3}), ModelError);
  m.reset(std::vector<int>{2, 3, 2});
  EXPECT_THROW(m.add_edge(1, 1), ModelError);
  EXPECT_THROW(m.add_edge(0, 3), ModelError);
  EXPECT_THROW(m.add_edge(-1, 0), ModelError);
  EXPECT_THROW(m.mutable_unary(3), ModelError);
  EXPECT_EQ(m.mutable_unary(1).size(), 3u);
  m.mutable_unary(1)[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(m.finalize(), ModelError);
  m.reset(std::vector<int>{2, 3, 2});
  m.add_edge(0, 2)[3] = kInf;
  EXPECT_THROW(m.finalize(), ModelError);
  m.reset(std::vector<int>{2, 3, 2});
  m.add_edge(0, 2)[3] = -kInf;  // a zero potential is allowed
  EXPECT_NO_THROW(m.finalize());
  EXPECT_EQ(m.log_score({1, 0, 1}), -kInf);
  // NaNs of either sign in a table, after a table holding -inf; the largest
  // finite values and subnormals are numbers.
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::signaling_NaN()}) {
    m.reset(std::vector<int>{2, 3, 2});
    m.add_edge(0, 2)[0] = -kInf;
    m.add_edge(1, 2)[5] = bad;
    EXPECT_THROW(m.finalize(), ModelError);
  }
  m.reset(std::vector<int>{2, 3, 2});
  const auto t = m.add_edge(1, 2);
  t[0] = std::numeric_limits<double>::max();
  t[1] = -std::numeric_limits<double>::max();
  t[2] = std::numeric_limits<double>::denorm_min();
  t[3] = -0.0;
  m.mutable_unary(0)[1] = -kInf;
  EXPECT_NO_THROW(m.finalize());
  EXPECT_EQ(m.edge_value(0, 0, 0), std::numeric_limits<double>::max());
  EXPECT_EQ(m.edge_value(0, 1, 0), -std::numeric_limits<double>::max());
}

TEST(PairwiseModel, ComesBackFromItsFactorGraph) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const RandomModel r = random_model(10, 25, seed);
    PairwiseModel m;
    build(r, m);
    const FactorGraph g = m.to_factor_graph();
    EXPECT_EQ(g.num_factors(), m.num_variables() + m.num_edges() + (m.constant() != 0.0 ? 1 : 0));
    expect_identical(PairwiseModel::from(g), m, seed);
  }
}

}  // namespace
}  // namespace pgm
