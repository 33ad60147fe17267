#include "pgm/evaluation.hpp"

#include <gtest/gtest.h>

#include "crf_test_util.hpp"
#include "pgm/methods.hpp"

namespace pgm {
namespace {

TEST(ClassificationReport, MatchesHandComputedCounts) {
  ClassificationReport r({"a", "b", "c"});
  // truth -> predicted
  const int pairs[][2] = {{0, 0}, {0, 0}, {0, 1}, {1, 1}, {1, 0}, {1, 1}, {2, 1}, {0, 0}};
  for (const auto& p : pairs) r.add(p[0], p[1]);
  r.finish();
  EXPECT_EQ(r.total, 8);
  EXPECT_EQ(r.correct, 5);
  EXPECT_DOUBLE_EQ(r.accuracy, 5.0 / 8.0);
  EXPECT_EQ(r.confusion(0, 0), 3);
  EXPECT_EQ(r.confusion(0, 1), 1);
  EXPECT_EQ(r.confusion(1, 0), 1);
  EXPECT_EQ(r.confusion(2, 1), 1);
  EXPECT_EQ(r.support, (std::vector<int>{4, 3, 1}));
  // a: tp 3, predicted 4, actual 4. b: tp 2, predicted 4, actual 3. c: never predicted.
  EXPECT_DOUBLE_EQ(r.precision[0], 0.75);
  EXPECT_DOUBLE_EQ(r.recall[0], 0.75);
  EXPECT_DOUBLE_EQ(r.precision[1], 0.5);
  EXPECT_DOUBLE_EQ(r.recall[1], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.f1[1], 2 * 0.5 * (2.0 / 3.0) / (0.5 + 2.0 / 3.0));
  EXPECT_DOUBLE_EQ(r.precision[2], 0.0);
  EXPECT_DOUBLE_EQ(r.recall[2], 0.0);
  EXPECT_DOUBLE_EQ(r.f1[2], 0.0);
  EXPECT_DOUBLE_EQ(r.macro_f1, (0.75 + r.f1[1] + 0.0) / 3.0);
  EXPECT_THROW(r.add(3, 0), ModelError);
}

std::vector<LabelledCrfGraph> grouped(const std::vector<std::string>& groups) {
  std::vector<LabelledCrfGraph> out;
  for (const auto& g : groups) {
    LabelledCrfGraph lg;
    lg.group = g;
    lg.graph.nodes = {{0, {}, {}}};
    lg.labels = {static_cast<int>(out.size() % 2)};
    out.push_back(lg);
  }
  return out;
}

TEST(LeaveOneGroupOut, OneFoldPerGroupNeverSplittingAGroup) {
  const auto data = grouped({"x", "y", "x", "z", "y", "x"});
  const auto folds = leave_one_group_out(data);
  ASSERT_EQ(folds.size(), 3u);
  EXPECT_EQ(folds[0].test_group, "x");
  EXPECT_EQ(folds[0].test, (std::vector<int>{0, 2, 5}));
  EXPECT_EQ(folds[0].train, (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(folds[1].test, (std::vector<int>{1, 4}));
  EXPECT_EQ(folds[2].test_group, "z");
  EXPECT_EQ(folds[2].train, (std::vector<int>{0, 1, 2, 4, 5}));
}

TEST(CrossValidate, TrainsPerFoldAndSumsTheCounts) {
  const auto data = grouped({"x", "y", "x", "z"});  // labels 0 1 0 1
  const auto folds = leave_one_group_out(data);
  CrfModel model({NodeType{"o", {"a", "b"}, {}, false, UnaryMode::kLinear, 1e-6}}, {});
  std::vector<std::size_t> train_sizes;
  // Always predicts class 0.
  const auto result = cross_validate(
      data, folds,
      [&](std::span<const LabelledCrfGraph> train) {
        train_sizes.push_back(train.size());
        return model;
      },
      [](const CrfModel&, std::span<const LabelledCrfGraph> test) {
        return std::vector<Assignment>(test.size(), Assignment{0});
      });
  EXPECT_EQ(train_sizes, (std::vector<std::size_t>{2, 3, 3}));
  ASSERT_EQ(result.folds.size(), 3u);
  EXPECT_DOUBLE_EQ(result.folds[0].reports[0].accuracy, 1.0);
  EXPECT_DOUBLE_EQ(result.folds[1].reports[0].accuracy, 0.0);
  ASSERT_EQ(result.total.size(), 1u);
  EXPECT_EQ(result.total[0].total, 4);
  EXPECT_DOUBLE_EQ(result.total[0].accuracy, 0.5);
  EXPECT_DOUBLE_EQ(result.total[0].recall[0], 1.0);
}

TEST(ScorePredictions, SkipsUnlabelledNodes) {
  CrfModel model({NodeType{"o", {"a", "b"}, {}, false, UnaryMode::kLinear, 1e-6}}, {});
  LabelledCrfGraph g;
  g.graph.nodes = {{0, {}, {}}, {0, {}, {}}, {0, {}, {}}};
  g.labels = {0, kUnlabelled, 1};
  const std::vector<LabelledCrfGraph> graphs{g};
  const std::vector<Assignment> pred{{0, 1, 0}};
  const auto reports = score_predictions(model, graphs, pred);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].total, 2);
  EXPECT_EQ(reports[0].correct, 1);
  EXPECT_EQ(reports[0].confusion(1, 0), 1);
  EXPECT_EQ(reports[0].support, (std::vector<int>{1, 1}));
}

// Two classes; unary scores a: 0, b: 1 (bias weights); an edge adds 2.5 when
// both ends are a. A two-node graph then scores aa 2.5, ab 1, ba 1, bb 2: the
// unary start bb is a local optimum for ICM, the exact MAP is aa.
CrfModel two_class_model() {
  NodeType nt{"o", {"a", "b"}, {}, true, UnaryMode::kLinear, 1e-6};
  EdgeType et{"near", 0, 0, {}, true, {}};
  CrfModel model({nt}, {et});
  const std::vector<double> w{0.0, 1.0, 2.5, 0.0, 0.0, 0.0};
  model.set_parameters(w);
  return model;
}

std::vector<LabelledCrfGraph> two_graphs() {
  LabelledCrfGraph pair;
  pair.group = "x";
  pair.graph.nodes = {{0, {}, {}}, {0, {}, {}}};
  pair.graph.edges = {{0, 1, 0, {}}};
  pair.labels = {0, kUnlabelled};
  LabelledCrfGraph single;
  single.group = "y";
  single.graph.nodes = {{0, {}, {}}};
  single.labels = {1};
  return {pair, single};
}

std::vector<NamedMapSolver> icm_and_junction_tree() {
  std::vector<NamedMapSolver> solvers;
  solvers.push_back({"icm", make_map_solver(Method::kIcm)});
  solvers.push_back({"junction-tree", make_map_solver(Method::kJunctionTree)});
  return solvers;
}

TEST(EvaluateMethods, ScoresEnergiesAndCountsMatchHandComputedValues) {
  const CrfModel model = two_class_model();
  const auto graphs = two_graphs();
  const auto solvers = icm_and_junction_tree();
  const std::vector<MethodScores> s = evaluate_methods(model, graphs, solvers);
  ASSERT_EQ(s.size(), 2u);

  EXPECT_EQ(s[0].method, "icm");
  EXPECT_EQ(s[0].node_types, (std::vector<std::string>{"o"}));
  EXPECT_EQ(s[0].graphs, 2);
  EXPECT_EQ(s[0].total, 2);  // the unlabelled node is not scored
  EXPECT_EQ(s[0].correct, 1);
  EXPECT_DOUBLE_EQ(s[0].accuracy, 0.5);
  // a: never predicted, F1 0; b: precision 1/2, recall 1, F1 2/3.
  EXPECT_DOUBLE_EQ(s[0].reports[0].f1[1], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s[0].macro_f1, (0.0 + 2.0 / 3.0) / 2.0);
  EXPECT_DOUBLE_EQ(s[0].energy_sum, -2.0 + -1.0);
  EXPECT_DOUBLE_EQ(s[0].mean_energy, -1.5);
  EXPECT_GE(s[0].seconds, 0.0);
  EXPECT_DOUBLE_EQ(s[0].seconds_per_graph, s[0].seconds / 2.0);

  EXPECT_EQ(s[1].method, "junction-tree");
  EXPECT_EQ(s[1].correct, 2);
  EXPECT_DOUBLE_EQ(s[1].accuracy, 1.0);
  EXPECT_DOUBLE_EQ(s[1].macro_f1, 1.0);
  EXPECT_DOUBLE_EQ(s[1].mean_energy, (-2.5 + -1.0) / 2.0);
}

TEST(EvaluateMethods, MergedFoldsEqualOneRunOverAllGraphs) {
  const CrfModel model = two_class_model();
  const auto graphs = two_graphs();
  const auto solvers = icm_and_junction_tree();
  const std::vector<MethodScores> whole = evaluate_methods(model, graphs, solvers);
  std::vector<MethodScores> merged = evaluate_methods(model, std::span(graphs).first(1), solvers);
  const std::vector<MethodScores> second = evaluate_methods(model, std::span(graphs).last(1), solvers);
  for (std::size_t m = 0; m < merged.size(); ++m) {
    merged[m].merge(second[m]);
    merged[m].finish();
    EXPECT_EQ(merged[m].graphs, whole[m].graphs);
    EXPECT_EQ(merged[m].total, whole[m].total);
    EXPECT_EQ(merged[m].correct, whole[m].correct);
    EXPECT_DOUBLE_EQ(merged[m].macro_f1, whole[m].macro_f1);
    EXPECT_DOUBLE_EQ(merged[m].mean_energy, whole[m].mean_energy);
    EXPECT_EQ(merged[m].reports[0].confusion, whole[m].reports[0].confusion);
  }
  EXPECT_THROW(merged[0].merge(merged[1]), ModelError);

  MethodScores sum;  // default-constructed: takes the first run's method and node types
  sum.merge(whole[1]);
  sum.merge(whole[1]);
  sum.finish();
  EXPECT_EQ(sum.method, "junction-tree");
  EXPECT_EQ(sum.graphs, 4);
  EXPECT_EQ(sum.total, 2 * whole[1].total);
  EXPECT_DOUBLE_EQ(sum.accuracy, whole[1].accuracy);
  EXPECT_DOUBLE_EQ(sum.mean_energy, whole[1].mean_energy);
}

TEST(EvaluateMethods, AFullyUnlabelledDatasetIsSolvedButNotScored) {
  const CrfModel model = two_class_model();
  auto graphs = two_graphs();
  for (auto& g : graphs) std::fill(g.labels.begin(), g.labels.end(), kUnlabelled);
  const auto solvers = icm_and_junction_tree();
  const std::vector<MethodScores> s = evaluate_methods(model, graphs, solvers);
  EXPECT_EQ(s[1].graphs, 2);
  EXPECT_EQ(s[1].total, 0);
  EXPECT_DOUBLE_EQ(s[1].accuracy, 0.0);
  EXPECT_DOUBLE_EQ(s[1].macro_f1, 0.0);
  EXPECT_DOUBLE_EQ(s[1].mean_energy, -1.75);
}

TEST(EvaluateMethods, RejectsALabelOutOfRange) {
  const CrfModel model = two_class_model();
  auto graphs = two_graphs();
  graphs[1].labels = {2};
  const auto solvers = icm_and_junction_tree();
  try {
    evaluate_methods(model, graphs, solvers);
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("graph 1 (group 'y'): node 0: label 2 out of range"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pgm
