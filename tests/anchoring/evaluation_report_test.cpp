// The outputs of `anchoring evaluate` from a small hand-made
// EvaluationResults: report.md holds the figures computed by hand below,
// results.json the document with the command and the options, and the two
// figure writers write PNG files of the documented size.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anchoring/evaluation.hpp"
#include "anchoring/evaluation_figures.hpp"
#include "anchoring/evaluation_report.hpp"

namespace {

namespace fs = std::filesystem;

// Two categories, two scenes; every count chosen so that the report's
// percentages, sums and means are easy to check by hand.
anchoring::EvaluationResults small_results() {
  anchoring::EvaluationResults r;
  r.categories = {"cup", "fork"};
  r.scenes = {"scene_a", "scene_b"};
  anchoring::BinaryReport a;
  a.different = {0.9, 0.75, 0.818, 12};
  a.same = {0.5, 0.8, 0.617, 5};
  a.average = {0.782, 0.766, 0.758, 17};
  a.accuracy = 0.766;
  r.similarity["a"] = a;
  r.similarity_counts["a"] = {4, 1, 3, 9};
  r.decisions.different_created = 5;
  r.decisions.different_associated = 1;
  r.decisions.same_created = 2;
  r.decisions.same_associated = 12;
  r.association = anchoring::make_binary_report(12, 2, 1, 5);
  for (const auto& m : anchoring::kTable7Methods) r.accuracy[m] = {};
  r.accuracy["Loc"] = {{1, 2}, {3, 6}, {4, 8}};
  r.accuracy["CRF+A+Loc"] = {{2, 3}, {4, 5}, {6, 8}};
  r.confusion = {{3, 1}, {1, 3}};
  r.similarity_samples = {{0.02, 0.1, 1}, {0.05, 0.3, 1}, {0.3, 0.9, 0}, {0.4, 0.5, 0}};
  r.removal.destroyed = 4;
  r.removal.destroyed_removed = 2;
  r.removal.destroyed_artifact = 1;
  r.removal.destroyed_present_reanchored = 1;
  r.removal.removed = 3;
  r.removal.removed_detected = 2;
  r.timings.training_seconds = {1.0, 2.0, 4.5};
  r.timings.feature_extraction_seconds = 0.0001234;
  r.timings.inference_seconds = 0.000002;
  r.timings.frame_pipeline_seconds = 0.0105;
  r.timings.scene_graphs = 40;
  r.timings.frames = 30;
  r.timings.total_seconds = 12.3456;
  anchoring::FoldResult f;
  f.scene = "scene_a";
  f.frames = 10;
  f.tracks = 4;
  f.full_system = {3, 4};
  f.local = {1, 4};
  r.folds.push_back(f);
  return r;
}

const nlohmann::json kOptions = {{"feature_set", "a"}, {"svm_c", 1.0}};
const std::string kCommand = "anchoring evaluate data --out out --svm-c 1";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t big_endian(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(b[at + i]);
  return v;
}

// Width and height from the IHDR chunk, after checking the signature, that
// IHDR comes first and that the file ends with an IEND chunk.
std::array<std::uint32_t, 2> png_size(const fs::path& path) {
  const std::string b = read_file(path);
  if (b.size() < 8 + 25 + 12) throw std::runtime_error(path.string() + ": too short for a PNG");
  if (b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) throw std::runtime_error(path.string() + ": no PNG signature");
  if (big_endian(b, 8) != 13 || b.compare(12, 4, "IHDR") != 0) throw std::runtime_error(path.string() + ": no IHDR");
  if (b.compare(b.size() - 8, 4, "IEND") != 0) throw std::runtime_error(path.string() + ": no IEND at the end");
  return {big_endian(b, 16), big_endian(b, 20)};
}

class EvaluationReportFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("evaluation_report_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(EvaluationReport, QuotesTheCommandTheScenesAndTheOptions) {
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  EXPECT_TRUE(contains(md, "```sh\n" + kCommand + "\n```")) << md;
  EXPECT_TRUE(contains(md, "Scenes (2): scene_a scene_b\n")) << md;
  EXPECT_TRUE(contains(md, "```json\n" + kOptions.dump(2) + "\n```")) << md;
}

TEST(EvaluationReport, Table4RowsHaveTwoDecimalsAndTheSupport) {
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  EXPECT_TRUE(contains(md, "### (a)\n\n| | precision | recall | F1 | support |\n")) << md;
  EXPECT_TRUE(contains(md, "| different object | 0.90 | 0.75 | 0.82 | 12 |\n")) << md;
  EXPECT_TRUE(contains(md, "| same object | 0.50 | 0.80 | 0.62 | 5 |\n")) << md;
  EXPECT_TRUE(contains(md, "| avg / total | 0.78 | 0.77 | 0.76 | 17 |\n")) << md;
}

TEST(EvaluationReport, Table5SumsTheRowsAndCountsTheCorrectDecisions) {
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  EXPECT_TRUE(contains(md, "| different object | 5 | 1 | 6 |\n")) << md;
  EXPECT_TRUE(contains(md, "| same object | 2 | 12 | 14 |\n")) << md;
  // Correct: different and created (5) plus same and associated (12).
  EXPECT_TRUE(contains(md, "Correct decisions: 17 of 20 (85.00 %).")) << md;
}

TEST(EvaluationReport, Table6IsTheAssociationReport) {
  // make_binary_report(12, 2, 1, 5): same precision 12/13, recall 12/14;
  // different precision 5/7, recall 5/6.
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  const auto table6 = md.substr(md.find("## Table 6"));
  EXPECT_TRUE(contains(table6, "| different object | 0.71 | 0.83 | 0.77 | 6 |\n")) << table6;
  EXPECT_TRUE(contains(table6, "| same object | 0.92 | 0.86 | 0.89 | 14 |\n")) << table6;
}

TEST(EvaluationReport, Table7GivesEachMethodsAccuracyWithItsCounts) {
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  EXPECT_TRUE(contains(md,
                       "| small objects (fork, knife, spoon) | 50.00 % (1/2) | 0.00 % (0/0) | 0.00 % (0/0) | "
                       "66.67 % (2/3) |\n"))
      << md;
  EXPECT_TRUE(contains(md, "| others | 50.00 % (3/6) | 0.00 % (0/0) | 0.00 % (0/0) | 80.00 % (4/5) |\n")) << md;
  EXPECT_TRUE(contains(md, "| total | 50.00 % (4/8) | 0.00 % (0/0) | 0.00 % (0/0) | 75.00 % (6/8) |\n")) << md;
}

TEST(EvaluationReport, LinksBothFigures) {
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  EXPECT_TRUE(contains(md, "![confusion matrix](confusion.png)")) << md;
  EXPECT_TRUE(contains(md, "![similarity](similarity.png)")) << md;
}

TEST(EvaluationReport, RemovalLineDerivesPresentPrecisionAndRecall) {
  // Present: 4 - 2 - 1 = 1; precision (2 + 1) / 4; recall 2 / 3.
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  EXPECT_TRUE(contains(md,
                       "Destroy events: 4, of removed objects: 2, of artifacts: 1, of objects still present: 1 "
                       "(1 of them anchored again later; precision 0.75); removed objects with an anchor: 3, "
                       "detected: 2 (recall 0.67).\n"))
      << md;
}

TEST(EvaluationReport, TimingsAreMeansInSecondsAndMilliseconds) {
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  EXPECT_TRUE(contains(md, "| training per fold (mean of 3) | 2.50 s |\n")) << md;
  EXPECT_TRUE(contains(md, "| feature extraction per scene graph (40 graphs) | 0.123 ms |\n")) << md;
  EXPECT_TRUE(contains(md, "| MAP inference per scene graph | 0.002 ms |\n")) << md;
  EXPECT_TRUE(contains(md, "| frame pipeline per frame (30 frames) | 10.500 ms |\n")) << md;
  EXPECT_TRUE(contains(md, "| whole evaluation | 12.35 s |\n")) << md;
}

TEST(EvaluationReport, EndsWithOneRowPerScene) {
  const std::string md = anchoring::evaluation_report_markdown(small_results(), kCommand, kOptions);
  const std::string last = "| scene_a | 10 | 4 | 75.00 % | 25.00 % |\n";
  ASSERT_GE(md.size(), last.size());
  EXPECT_EQ(md.substr(md.size() - last.size()), last);
}

TEST(EvaluationReport, WithoutATable7MethodThrows) {
  auto r = small_results();
  r.accuracy.erase("CRF+A");
  EXPECT_THROW(anchoring::evaluation_report_markdown(r, kCommand, kOptions), std::out_of_range);
}

TEST(EvaluationReport, ConfusionTitleHasTheFullSystemsAccuracyAndTracks) {
  EXPECT_EQ(anchoring::confusion_figure_title(small_results()), "CRF+A+Loc per track: accuracy 75.00 % (8 tracks)");
}

TEST(EvaluationReport, ResultsJsonIsToJsonWithCommandAndOptions) {
  const auto r = small_results();
  const nlohmann::json j = anchoring::evaluation_results_json(r, kCommand, kOptions);
  EXPECT_EQ(j.at("command"), kCommand);
  EXPECT_EQ(j.at("options"), kOptions);
  nlohmann::json rest = j;
  rest.erase("command");
  rest.erase("options");
  EXPECT_EQ(rest, anchoring::to_json(r));
}

TEST_F(EvaluationReportFiles, WritesResultsJsonAndReportMd) {
  const auto r = small_results();
  anchoring::write_evaluation_outputs(dir_, r, kCommand, kOptions);
  EXPECT_EQ(nlohmann::json::parse(read_file(dir_ / "results.json")),
            anchoring::evaluation_results_json(r, kCommand, kOptions));
  EXPECT_EQ(read_file(dir_ / "report.md"), anchoring::evaluation_report_markdown(r, kCommand, kOptions));
}

TEST_F(EvaluationReportFiles, ConfusionPngIsSizedByTheNumberOfCategories) {
  const auto r = small_results();
  anchoring::write_confusion_png(r.categories, r.confusion, anchoring::confusion_figure_title(r),
                                 dir_ / "confusion.png");
  // 130 + 56 k by 140 + 56 k for k = 2.
  EXPECT_EQ(png_size(dir_ / "confusion.png"), (std::array<std::uint32_t, 2>{242, 252}));
  const std::vector<std::string> three = {"cup", "fork", "knife"};
  anchoring::write_confusion_png(three, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, "three", dir_ / "three.png");
  EXPECT_EQ(png_size(dir_ / "three.png"), (std::array<std::uint32_t, 2>{298, 308}));
}

TEST_F(EvaluationReportFiles, SimilarityPngIs640By480AndDrawsATrainedBoundary) {
  const auto r = small_results();
  anchoring::write_similarity_png(r.similarity_samples, r.similarity_all, dir_ / "no_boundary.png");
  EXPECT_EQ(png_size(dir_ / "no_boundary.png"), (std::array<std::uint32_t, 2>{640, 480}));
  const anchoring::SimilarityModel boundary(features::SimilarityFeatureSet::kA, 2, {0.2, 0.5}, {0.1, 0.3}, {0.6, 0.8},
                                            0.0);
  anchoring::write_similarity_png(r.similarity_samples, boundary, dir_ / "boundary.png");
  EXPECT_EQ(png_size(dir_ / "boundary.png"), (std::array<std::uint32_t, 2>{640, 480}));
  EXPECT_NE(read_file(dir_ / "boundary.png"), read_file(dir_ / "no_boundary.png"));
  anchoring::write_similarity_png({}, {}, dir_ / "empty.png");
  EXPECT_EQ(png_size(dir_ / "empty.png"), (std::array<std::uint32_t, 2>{640, 480}));
}

TEST_F(EvaluationReportFiles, AFigureInAMissingDirectoryThrowsAndWritesNothing) {
  const auto r = small_results();
  const fs::path missing = dir_ / "missing" / "confusion.png";
  EXPECT_THROW(anchoring::write_confusion_png(r.categories, r.confusion, "t", missing), std::runtime_error);
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_THROW(anchoring::write_similarity_png(r.similarity_samples, r.similarity_all, missing), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

}  // namespace
