#include "pgm/crf_model.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "crf_test_util.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/crf_graph.hpp"

namespace pgm {
namespace {

using testing::randomize_weights;
using testing::small_model;

NodeType paper_node_type() {
  NodeType nt;
  nt.name = "object";
  nt.classes = {"mug", "dish", "spoon", "fork", "knife", "glass", "bottle", "book", "keyboard"};
  nt.features = {"volume", "area_h", "area_v", "elong_h", "elong_v", "table_border_distance", "table_center_distance"};
  nt.unary_mode = UnaryMode::kConfidenceScaled;
  return nt;
}

EdgeType paper_edge_type() {
  EdgeType et;
  et.name = "near";
  et.features = {
      "bias", "volume_ratio", "hdist_centroids", "table_border_diff", "table_center_diff", "table_angle_diff"};
  return et;
}

TEST(CrfModel, DefaultConfigurationHasThePapersWeightCount) {
  const CrfModel m({paper_node_type()}, {paper_edge_type()});
  EXPECT_EQ(m.num_node_parameters(), 63);
  EXPECT_EQ(m.num_edge_parameters(), 486);
  EXPECT_EQ(m.num_parameters(), 549);
}

TEST(CrfModel, TiesChangeTheWeightCount) {
  EdgeType et = paper_edge_type();
  et.ties = {{TieKind::kSymmetric, -1}, {TieKind::kFull, -1},     {TieKind::kDiagonal, -1},
             {TieKind::kFull, -1},      {TieKind::kTranspose, 3}, {TieKind::kPotts, -1}};
  const CrfModel m({paper_node_type()}, {et});
  EXPECT_EQ(m.num_edge_parameters(), 45 + 81 + 9 + 81 + 0 + 1);
}

TEST(CrfModel, TiedMatricesHaveTheirStructure) {
  std::mt19937 rng(1);
  for (TieKind tie : {TieKind::kSymmetric, TieKind::kTranspose, TieKind::kDiagonal, TieKind::kPotts}) {
    CrfModel m = small_model(4, 1, 2, UnaryMode::kLinear, tie);
    randomize_weights(m, rng);
    const Eigen::MatrixXd t0 = m.pairwise_weights(0, 0);
    const Eigen::MatrixXd t1 = m.pairwise_weights(0, 1);
    if (tie == TieKind::kSymmetric) {
      EXPECT_EQ(t0, t0.transpose());
      EXPECT_NE(t0(0, 1), 0.0);
    }
    if (tie == TieKind::kTranspose) {
      EXPECT_EQ(t0, t1.transpose());
    }
    if (tie == TieKind::kDiagonal) {
      EXPECT_EQ(t0, Eigen::MatrixXd(t0.diagonal().asDiagonal()));
      EXPECT_NE(t0(2, 2), 0.0);
    }
    if (tie == TieKind::kPotts) {
      EXPECT_EQ(t0, Eigen::MatrixXd(Eigen::MatrixXd::Identity(4, 4) * t0(0, 0)));
      EXPECT_NE(t0(0, 0), 0.0);
    }
    EXPECT_NE(t1, t1.transpose());
  }
}

TEST(CrfModel, RejectsTiesThatCannotHold) {
  NodeType a{"a", {"x", "y"}, {}, true, UnaryMode::kLinear, 1e-6};
  NodeType b{"b", {"p", "q", "r"}, {}, true, UnaryMode::kLinear, 1e-6};
  EXPECT_THROW(CrfModel({a, b}, {EdgeType{"ab", 0, 1, {}, true, {{TieKind::kSymmetric, -1}}}}), ModelError);
  EXPECT_THROW(CrfModel({a}, {EdgeType{"aa", 0, 0, {"g"}, true, {{TieKind::kTranspose, 1}, {TieKind::kTranspose, 0}}}}),
               ModelError);
  EXPECT_THROW(CrfModel({a}, {EdgeType{"aa", 0, 0, {"g"}, false, {{TieKind::kTranspose, 0}}}}), ModelError);
  EXPECT_THROW(CrfModel({a}, {EdgeType{"aa", 0, 0, {"g"}, true, {{TieKind::kFull, -1}}}}), ModelError);
  EXPECT_THROW(CrfModel({a}, {EdgeType{"aa", 0, 3, {}, true, {}}}), ModelError);
  EXPECT_THROW(CrfModel({NodeType{"empty", {}, {}, true, UnaryMode::kLinear, 1e-6}}, {}), ModelError);
  EXPECT_NO_THROW(CrfModel({a, b}, {EdgeType{"ab", 0, 1, {}, true, {}}}));
}

// A two-node model computed by hand: unary w_l . f (Eq. 2), scaled by the
// confidence (Eq. 7) or with log c added, and theta(l1, l2) . g (Eq. 3).
TEST(CrfModel, InstantiateComputesTheScoresOfEqs2_3And7) {
  for (UnaryMode mode : {UnaryMode::kLinear, UnaryMode::kConfidenceScaled, UnaryMode::kConfidencePrior}) {
    NodeType nt{"o", {"a", "b"}, {"f"}, true, mode, 1e-6};
    EdgeType et{"e", 0, 0, {"g"}, false, {}};
    CrfModel m({nt}, {et});
    // Unary: w_a = (2, 1) (feature, bias), w_b = (-1, 0.5). Pairwise theta_g = [[1, 2], [3, 4]].
    // Free weights of a full tie are row-major in the first class.
    m.set_parameters(std::vector<double>{2, 1, -1, 0.5, 1, 2, 3, 4});
    CrfGraph g;
    g.nodes = {{0, {3.0}, {0.25, 0.75}}, {0, {-1.0}, {}}};
    g.edges = {{1, 0, 0, {0.5}}};  // first endpoint is node 1
    const FactorGraph fg = instantiate(m, g);
    ASSERT_EQ(fg.num_variables(), 2);
    ASSERT_EQ(fg.num_factors(), 3);
    const double ua = 2 * 3 + 1;     // 7
    const double ub = -1 * 3 + 0.5;  // -2.5
    Eigen::Vector2d u0(ua, ub);
    if (mode == UnaryMode::kConfidenceScaled) u0 = Eigen::Vector2d(0.25 * ua, 0.75 * ub);
    if (mode == UnaryMode::kConfidencePrior) u0 = Eigen::Vector2d(ua + std::log(0.25), ub + std::log(0.75));
    EXPECT_NEAR(fg.factor(0).log_table()[0], u0[0], 1e-12);
    EXPECT_NEAR(fg.factor(0).log_table()[1], u0[1], 1e-12);
    EXPECT_NEAR(fg.factor(1).log_table()[0], -2 + 1, 1e-12);  // node 1 has no confidence
    EXPECT_NEAR(fg.factor(1).log_table()[1], 1 + 0.5, 1e-12);
    // Edge factor on (node 1, node 0), entry (a, b) = theta(a, b) * 0.5.
    EXPECT_EQ(fg.factor(2).scope(), (std::vector<VarIndex>{1, 0}));
    EXPECT_NEAR(fg.factor(2).log_table()[0 + 2 * 1], 2 * 0.5, 1e-12);  // (a=0, b=1)
    EXPECT_NEAR(fg.factor(2).log_table()[1 + 2 * 0], 3 * 0.5, 1e-12);  // (a=1, b=0)
    EXPECT_NEAR(fg.log_score({1, 0}), u0[1] + (-2 + 1) + 2 * 0.5, 1e-12);
  }
}

// confidence_features: the log-confidences are effective features after the
// bias, with weights of their own, U(l) = w_l . [f, 1, log c].
TEST(CrfModel, ConfidenceFeaturesAreLearntColumnsAfterTheBias) {
  NodeType nt{"o", {"a", "b"}, {"f"}, true, UnaryMode::kConfidenceFeatures, 1e-3};
  CrfModel m({nt}, {});
  ASSERT_EQ(nt.num_effective_features(), 4);
  EXPECT_EQ(nt.feature_name(1), "bias");
  EXPECT_EQ(nt.feature_name(2), "log_confidence:a");
  EXPECT_EQ(nt.feature_name(3), "log_confidence:b");
  ASSERT_EQ(m.num_parameters(), 8);
  // w_a = (2, 1, 0.5, -1), w_b = (-1, 0.5, 0, 2).
  m.set_parameters(std::vector<double>{2, 1, 0.5, -1, -1, 0.5, 0, 2});
  CrfGraph g;
  g.nodes = {{0, {3.0}, {0.25, 0.75}}, {0, {-1.0}, {}}, {0, {0.0}, {0.0, 1.0}}};
  const FactorGraph fg = instantiate(m, g);
  const double la = std::log(0.25), lb = std::log(0.75);
  EXPECT_NEAR(fg.factor(0).log_table()[0], 2 * 3 + 1 + 0.5 * la - lb, 1e-12);
  EXPECT_NEAR(fg.factor(0).log_table()[1], -1 * 3 + 0.5 + 2 * lb, 1e-12);
  // No confidences: log 1 = 0 in every confidence column.
  EXPECT_NEAR(fg.factor(1).log_table()[0], -2 + 1, 1e-12);
  EXPECT_NEAR(fg.factor(1).log_table()[1], 1 + 0.5, 1e-12);
  // A zero confidence counts as the floor.
  EXPECT_NEAR(fg.factor(2).log_table()[0], 1 + 0.5 * std::log(1e-3), 1e-12);
  EXPECT_NEAR(fg.factor(2).log_table()[1], 0.5, 1e-12);
  // The pairwise form gives the same unaries.
  const PairwiseModel pm = instantiate_pairwise(m, g);
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < 2; ++l)
      EXPECT_DOUBLE_EQ(pm.unary(static_cast<VarIndex>(i))[static_cast<std::size_t>(l)], fg.factor(i).log_table()[l]);
  EXPECT_EQ(parse_unary_mode("confidence_features"), UnaryMode::kConfidenceFeatures);
}

TEST(CrfModel, ZeroConfidenceUnderThePriorUsesTheFloor) {
  NodeType nt{"o", {"a", "b"}, {}, true, UnaryMode::kConfidencePrior, 1e-4};
  CrfModel m({nt}, {});
  CrfGraph g;
  g.nodes = {{0, {}, {0.0, 1.0}}};
  const FactorGraph fg = instantiate(m, g);
  EXPECT_DOUBLE_EQ(fg.factor(0).log_table()[0], std::log(1e-4));
  EXPECT_DOUBLE_EQ(fg.factor(0).log_table()[1], 0.0);
}

TEST(CrfModel, StandardisationIsAppliedBeforeTheWeightsAndNotToTheBias) {
  NodeType nt{"o", {"a", "b"}, {"f"}, true, UnaryMode::kLinear, 1e-6};
  CrfModel m({nt}, {});
  m.set_parameters(std::vector<double>{1, 10, 0, 0});
  m.set_node_standardization(0, Standardization{{4.0}, {2.0}});
  CrfGraph g;
  g.nodes = {{0, {8.0}, {}}};
  EXPECT_DOUBLE_EQ(instantiate(m, g).factor(0).log_table()[0], (8.0 - 4.0) / 2.0 + 10.0);
  EXPECT_THROW(m.set_node_standardization(0, Standardization{{1.0}, {0.0}}), ModelError);
}

TEST(CrfModel, FitStandardizationGivesMeanAndDeviationAndLeavesConstantsAlone) {
  CrfModel m = small_model(2, 2, 1, UnaryMode::kLinear, TieKind::kFull);
  LabelledCrfGraph g;
  g.graph.nodes = {{0, {1.0, 5.0}, {}}, {0, {3.0, 5.0}, {}}, {0, {5.0, 5.0}, {}}};
  g.graph.edges = {{0, 1, 0, {2.0}}, {1, 2, 0, {4.0}}};
  g.labels = {0, 1, 0};
  fit_standardization(m, std::vector<LabelledCrfGraph>{g});
  const Standardization& s = m.node_standardization(0);
  EXPECT_DOUBLE_EQ(s.mean[0], 3.0);
  EXPECT_NEAR(s.scale[0], std::sqrt(8.0 / 3.0), 1e-12);
  EXPECT_EQ(s.mean[1], 0.0);
  EXPECT_EQ(s.scale[1], 1.0);
  EXPECT_DOUBLE_EQ(m.edge_standardization(0).mean[0], 3.0);
  EXPECT_DOUBLE_EQ(m.edge_standardization(0).scale[0], 1.0);
}

TEST(CrfGraph, ValidateNamesTheBadPart) {
  CrfModel m = small_model(2, 1, 1, UnaryMode::kConfidenceScaled, TieKind::kFull);
  CrfGraph g;
  g.nodes = {{0, {1.0}, {}}, {0, {2.0}, {0.5, 0.5}}};
  g.edges = {{0, 1, 0, {1.0}}};
  EXPECT_NO_THROW(validate(m, g));
  auto expect_error = [&](CrfGraph bad, const std::string& text) {
    try {
      validate(m, bad);
      FAIL() << "expected ModelError containing " << text;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  CrfGraph b1 = g;
  b1.nodes[1].features.push_back(3.0);
  expect_error(b1, "node 1");
  CrfGraph b2 = g;
  b2.edges[0].second = 5;
  expect_error(b2, "edge 0");
  CrfGraph b3 = g;
  b3.nodes[0].confidence = {1.0};
  expect_error(b3, "confidences");
  CrfGraph b4 = g;
  b4.nodes[0].features[0] = NAN;
  expect_error(b4, "not finite");
  CrfGraph b5 = g;
  b5.edges[0].second = 0;
  expect_error(b5, "both endpoints");
}

TEST(CrfGraph, PairwiseFastPathScoresLikeTheFactorGraph) {
  std::mt19937 rng(9);
  CrfModel m = small_model(3, 2, 2, UnaryMode::kConfidenceScaled, TieKind::kTranspose);
  randomize_weights(m, rng);
  const LabelledCrfGraph g = testing::random_graph(m, 6, 0.6, true, rng);
  const FactorGraph fg = instantiate(m, g.graph);
  const PairwiseModel pm = instantiate_pairwise(m, g.graph);
  EXPECT_NEAR(fg.log_score(g.labels), pm.log_score(g.labels), 1e-12);
}

TEST(CrfGraph, InstantiatorRebuildsTheSameModelAsTheFactorGraphPathInPlace) {
  std::mt19937 rng(12);
  CrfModel m = small_model(4, 3, 2, UnaryMode::kConfidenceScaled, TieKind::kFull);
  randomize_weights(m, rng);
  PairwiseInstantiator inst(m);
  PairwiseModel pm;
  // Graphs of growing and shrinking size into the same target.
  for (int n : {8, 3, 12, 1, 7}) {
    const LabelledCrfGraph g = testing::random_graph(m, n, 0.5, true, rng);
    inst.instantiate(g.graph, pm);
    const PairwiseModel ref = PairwiseModel::from(instantiate(m, g.graph));
    ASSERT_EQ(pm.num_variables(), ref.num_variables());
    ASSERT_EQ(pm.num_edges(), ref.num_edges());
    for (VarIndex v = 0; v < pm.num_variables(); ++v) {
      const auto a = pm.unary(v);
      const auto b = ref.unary(v);
      ASSERT_EQ(std::vector<double>(a.begin(), a.end()), std::vector<double>(b.begin(), b.end())) << "variable " << v;
    }
    for (int e = 0; e < pm.num_edges(); ++e) {
      EXPECT_EQ(pm.edges()[static_cast<std::size_t>(e)].i, ref.edges()[static_cast<std::size_t>(e)].i);
      EXPECT_EQ(pm.edges()[static_cast<std::size_t>(e)].j, ref.edges()[static_cast<std::size_t>(e)].j);
      for (int a = 0; a < pm.cardinality(pm.edges()[static_cast<std::size_t>(e)].i); ++a) {
        for (int b = 0; b < pm.cardinality(pm.edges()[static_cast<std::size_t>(e)].j); ++b) {
          EXPECT_EQ(pm.edge_value(e, a, b), ref.edge_value(e, a, b)) << "edge " << e;
        }
      }
    }
    EXPECT_EQ(pm.log_score(g.labels), ref.log_score(g.labels));
  }
  // A bad graph is refused as validate() refuses it.
  LabelledCrfGraph bad = testing::random_graph(m, 3, 1.0, true, rng);
  bad.graph.nodes[1].features[0] = std::nan("");
  EXPECT_THROW(inst.instantiate(bad.graph, pm), ModelError);
}

}  // namespace
}  // namespace pgm
