#include "pgm/factor_graph.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "pgm/pairwise_model.hpp"

namespace pgm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(FactorGraph, FirstScopeVariableChangesFastest) {
  FactorGraph g;
  g.add_variable(2);
  g.add_variable(3);
  Eigen::ArrayXd t(6);
  t << 0, 1, 2, 3, 4, 5;
  const FactorIndex f = g.add_factor({0, 1}, t);
  // labels (a=1, b=2) -> 1 + 2 * 2 = 5
  EXPECT_EQ(g.factor(f).index_of({1, 2}), 5u);
  EXPECT_EQ(g.factor(f).labels_of(3), (std::vector<int>{1, 1}));
  EXPECT_DOUBLE_EQ(g.log_score({1, 2}), 5.0);
}

TEST(FactorGraph, PairwiseMatrixRowsAreTheFirstVariable) {
  FactorGraph g;
  g.add_variables(2, 2);
  Eigen::MatrixXd m(2, 2);
  m << 1, 2, 3, 4;
  g.add_pairwise(0, 1, m);
  EXPECT_DOUBLE_EQ(g.log_score({1, 0}), 3.0);
  EXPECT_DOUBLE_EQ(g.log_score({0, 1}), 2.0);
  EXPECT_DOUBLE_EQ(g.energy({1, 1}), -4.0);
}

TEST(FactorGraph, RejectsBadFactors) {
  FactorGraph g;
  g.add_variables(2, 2);
  EXPECT_THROW(g.add_factor({0, 0}, Eigen::ArrayXd::Zero(4)), ModelError);
  EXPECT_THROW(g.add_factor({0, 2}, Eigen::ArrayXd::Zero(4)), ModelError);
  EXPECT_THROW(g.add_factor({0, 1}, Eigen::ArrayXd::Zero(3)), ModelError);
  Eigen::ArrayXd bad = Eigen::ArrayXd::Zero(2);
  bad[1] = std::nan("");
  EXPECT_THROW(g.add_unary(0, bad), ModelError);
  bad[1] = kInf;
  EXPECT_THROW(g.add_unary(0, bad), ModelError);
  EXPECT_THROW(g.add_variable(0), ModelError);
  EXPECT_THROW(g.log_score({0, 2}), ModelError);
  EXPECT_THROW(g.log_score({0}), ModelError);
}

TEST(FactorGraph, ZeroPotentialsGiveInfiniteEnergyWithoutNaN) {
  FactorGraph g;
  g.add_variables(2, 2);
  Eigen::MatrixXd m(2, 2);
  m << 0, -kInf, -kInf, 0;
  g.add_pairwise(0, 1, m);
  EXPECT_EQ(g.energy({0, 1}), kInf);
  EXPECT_DOUBLE_EQ(g.energy({1, 1}), 0.0);
}

TEST(FactorGraph, ClampingAllowsOnlyTheObservedLabel) {
  FactorGraph g;
  g.add_variables(2, 3);
  const FactorGraph c = g.clamped({{1, 2}});
  EXPECT_EQ(c.num_variables(), 2);
  EXPECT_EQ(c.energy({0, 1}), kInf);
  EXPECT_DOUBLE_EQ(c.energy({0, 2}), 0.0);
  EXPECT_THROW(g.clamped({{1, 3}}), ModelError);
  EXPECT_THROW(g.clamped({{2, 0}}), ModelError);
}

TEST(PairwiseModel, MergesParallelFactorsAndMatchesTheGraphScore) {
  FactorGraph g;
  g.add_variable(2);
  g.add_variable(3);
  g.add_variable(1);
  Eigen::MatrixXd a(2, 3);
  a << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  Eigen::MatrixXd b(3, 2);  // the same pair, reversed orientation
  b << 1, 2, 3, 4, 5, 6;
  g.add_pairwise(0, 1, a);
  g.add_pairwise(1, 0, b);
  g.add_unary(0, Eigen::ArrayXd::LinSpaced(2, -1, 1));
  g.add_unary(0, Eigen::ArrayXd::Constant(2, 0.25));
  g.add_factor({}, Eigen::ArrayXd::Constant(1, 7.0));
  Eigen::MatrixXd c(1, 3);
  c << 1, 1, 1;
  g.add_pairwise(2, 1, c);
  const PairwiseModel m = PairwiseModel::from(g);
  EXPECT_EQ(m.num_edges(), 2);
  EXPECT_DOUBLE_EQ(m.constant(), 7.0);
  for (int x = 0; x < 2; ++x) {
    for (int y = 0; y < 3; ++y) {
      const Assignment s{x, y, 0};
      EXPECT_NEAR(m.log_score(s), g.log_score(s), 1e-12);
    }
  }
  ASSERT_EQ(m.incident(1).size(), 2u);
  EXPECT_EQ(m.incident(1)[0].other, 0);
  EXPECT_FALSE(m.incident(1)[0].is_first);
}

TEST(PairwiseModel, OrientsEveryEdgeTableFromBothEndpoints) {
  FactorGraph g;
  g.add_variable(2);
  g.add_variable(3);
  g.add_variable(4);
  Eigen::MatrixXd a(2, 3);
  a << 1, 2, 3, 4, 5, 6;
  Eigen::MatrixXd b(4, 3);  // oriented (2, 1)
  b << 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21;
  g.add_pairwise(0, 1, a);
  g.add_pairwise(2, 1, b);
  const PairwiseModel m = PairwiseModel::from(g);
  const auto& t = m.oriented_pairwise();
  for (VarIndex v = 0; v < m.num_variables(); ++v) {
    for (const PairwiseModel::Incidence& inc : m.incident(v)) {
      for (int x = 0; x < m.cardinality(v); ++x) {
        for (int y = 0; y < m.cardinality(inc.other); ++y) {
          const double expected = inc.is_first ? m.edge_value(inc.edge, x, y) : m.edge_value(inc.edge, y, x);
          EXPECT_EQ(t[static_cast<std::size_t>(inc.table + x + m.cardinality(v) * y)], expected)
              << "variable " << v << ", edge " << inc.edge << ", labels " << x << ", " << y;
        }
      }
    }
  }
  for (int e = 0; e < m.num_edges(); ++e) {
    const PairwiseModel::Edge& ed = m.edges()[static_cast<std::size_t>(e)];
    EXPECT_EQ(t[static_cast<std::size_t>(ed.offset + 1 + m.cardinality(ed.i) * 2)], m.edge_value(e, 1, 2));
  }
}

TEST(PairwiseModel, RejectsHigherOrderFactors) {
  FactorGraph g;
  g.add_variables(3, 2);
  g.add_factor({0, 1, 2}, Eigen::ArrayXd::Zero(8));
  EXPECT_THROW(PairwiseModel::from(g), ModelError);
}

}  // namespace
}  // namespace pgm
