#include "pgm/evaluation.hpp"

#include <gtest/gtest.h>

#include "crf_test_util.hpp"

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

}  // namespace
}  // namespace pgm
