#include "pgm/crf_model_io.hpp"

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>

#include <unistd.h>

#include <gtest/gtest.h>

#include "crf_test_util.hpp"
#include "pgm/crf_dataset.hpp"

namespace pgm {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("pgm_crf_io_test_" + std::to_string(::getpid()) + "_" + name);
}

CrfModel every_feature_model() {
  NodeType a{"object", {"mug", "plate", "spoon"}, {"volume", "area_h"}, true, UnaryMode::kConfidenceScaled, 1e-6};
  NodeType b{"furniture", {"table", "shelf", "chair"}, {"height"}, false, UnaryMode::kConfidencePrior, 0.01};
  NodeType c{"marker", {"on", "off"}, {}, true, UnaryMode::kLinear, 1e-6};
  EdgeType oo{
      "near", 0,
      0,      {"dist", "angle", "ratio"},
      true,   {{TieKind::kSymmetric, -1}, {TieKind::kTranspose, 3}, {TieKind::kDiagonal, -1}, {TieKind::kFull, -1}}};
  EdgeType ob{"on_top", 0, 1, {"dz"}, false, {}};
  EdgeType cb{"marks", 2, 1, {}, true, {}};
  CrfModel m({a, b, c}, {oo, ob, cb});
  std::mt19937 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> w(static_cast<std::size_t>(m.num_parameters()));
  for (double& x : w) x = n(rng) * std::pow(10.0, static_cast<int>(n(rng) * 5));
  w[0] = 0.1;
  w[1] = 1e-300;
  w[2] = -3.5e17;
  w[3] = std::numeric_limits<double>::denorm_min();
  w[4] = 1.0 / 3.0;
  m.set_parameters(w);
  m.set_node_standardization(0, Standardization{{0.1, 1.0 / 7.0}, {2.5, 1e-8}});
  m.set_edge_standardization(0, Standardization{{1.0, 2.0, 3.0}, {0.3, 0.7, 11.0}});
  return m;
}

TEST(CrfModelFile, RoundTripsExactly) {
  const CrfModel m = every_feature_model();
  TrainingSummary s;
  s.algorithm = "lbfgs";
  s.termination = "ftol_rel reached";
  s.success = true;
  s.iterations = 17;
  s.evaluations = 21;
  s.initial_objective = 2.1972245773362196;
  s.final_objective = 0.12345678901234567;
  s.gradient_norm = 1e-7 / 3.0;
  s.seconds = 0.25;
  s.num_graphs = 3000;
  s.num_parameters = m.num_parameters();
  s.l2_node = 1e-3;
  s.l2_edge = 0.1;
  s.class_weights = true;
  const auto path = temp_path("model.json");
  write_crf_model(path, m, s);
  const CrfModelFile back = read_crf_model(path);
  EXPECT_TRUE(back.model == m);
  ASSERT_TRUE(back.training.has_value());
  EXPECT_EQ(*back.training, s);
  // Writing it again gives the same text.
  EXPECT_EQ(format_crf_model(back.model, back.training), format_crf_model(m, s));
  std::filesystem::remove(path);
}

TEST(CrfModelFile, WithoutTrainingSummaryRoundTrips) {
  CrfModel m = testing::small_model(2, 1, 1, UnaryMode::kLinear, TieKind::kFull);
  const CrfModelFile back = parse_crf_model(format_crf_model(m));
  EXPECT_TRUE(back.model == m);
  EXPECT_FALSE(back.training.has_value());
}

void expect_format_error(const std::string& text, const std::string& fragment) {
  try {
    parse_crf_model(text, "bad.json");
    FAIL() << "expected FormatError containing '" << fragment << "'";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

TEST(CrfModelFile, MalformedFilesNameTheProblem) {
  const std::string good = format_crf_model(testing::small_model(2, 1, 1, UnaryMode::kLinear, TieKind::kSymmetric));
  expect_format_error("{ not json", "not valid JSON");
  expect_format_error("[1, 2]", "expected a JSON object");
  expect_format_error(replace(good, "pgm-crf-model", "something-else"), "format");
  expect_format_error(replace(good, "\"version\": 1", "\"version\": 9"), "unsupported version 9");
  expect_format_error(replace(good, "\"unary_mode\": \"linear\"", "\"unary_mode\": \"cubic\""),
                      "node_types[0].unary_mode");
  expect_format_error(replace(good, "\"classes\"", "\"klasses\""), "node_types[0].classes: missing");
  expect_format_error(replace(good, "\"tie\": \"symmetric\"", "\"tie\": \"loose\""), "edge_types[0].weights[0].tie");
  expect_format_error(replace(good, "\"first\": \"object\"", "\"first\": \"ghost\""), "unknown node type 'ghost'");
  // An asymmetric matrix under a symmetric tie.
  CrfModel asym = testing::small_model(2, 1, 1, UnaryMode::kLinear, TieKind::kSymmetric);
  std::vector<double> w(static_cast<std::size_t>(asym.num_parameters()), 0.0);
  const auto idx = asym.edge_parameter_index(0);
  w[static_cast<std::size_t>(idx[(0 + 2 * 1) * 2 + 0])] = 0.5;  // theta_g0(0, 1) = theta_g0(1, 0) = 0.5
  asym.set_parameters(w);
  const std::string text = format_crf_model(asym);
  expect_format_error(replace(text, "0.5", "0.25"), "breaks the symmetric tie");
}

// A model file with a selection of two candidates scored on two folds.
std::string file_with_selection(SelectionRule rule) {
  TrainingSummary s;
  s.num_parameters = 0;
  SelectionResult r;
  r.scheme = "leave-one-group-out";
  r.folds = 2;
  r.solver = "icm";
  r.rule = rule;
  r.chosen = 1;
  SelectionCandidate a;
  a.l2_node = 0.01;
  a.l2_edge = kNoEdges;
  a.correct = 7;
  a.total = 10;
  a.fold_correct = {3, 4};
  a.fold_total = {5, 5};
  SelectionCandidate b = a;
  b.variant = "potts/symmetric";
  b.l2_edge = 1.0;
  b.correct = 9;
  b.fold_correct = {5, 4};
  r.candidates = {a, b};
  s.selection = r;
  return format_crf_model(testing::small_model(2, 1, 1, UnaryMode::kLinear, TieKind::kSymmetric), s);
}

TEST(CrfModelFile, TheSelectionKeepsItsRuleAndEachFoldsCounts) {
  const std::string text = file_with_selection(SelectionRule::kOneSe);
  const CrfModelFile back = parse_crf_model(text, "m.json");
  ASSERT_TRUE(back.training && back.training->selection);
  const SelectionResult& r = *back.training->selection;
  EXPECT_EQ(r.rule, SelectionRule::kOneSe);
  EXPECT_EQ(r.candidates[1].fold_correct, (std::vector<int>{5, 4}));
  EXPECT_EQ(r.candidates[1].fold_total, (std::vector<int>{5, 5}));
  EXPECT_NE(text.find("\"rule\": \"one-se\""), std::string::npos);

  // A file written before the rule and the counts were kept: best, no counts.
  std::string old = replace(text, "\"rule\": \"one-se\",", "");
  for (int k = 0; k < 2; ++k) {
    const auto from = old.find("\"fold_correct\"");
    const auto to = old.find(']', old.find("\"fold_total\"", from));
    ASSERT_NE(from, std::string::npos);
    old.erase(from, to + 1 - from);
  }
  // Trailing commas left by the erasures, before "l2_edge" (keys are sorted).
  const CrfModelFile older = parse_crf_model(std::regex_replace(old, std::regex(",\\s*,"), ","), "m.json");
  ASSERT_TRUE(older.training && older.training->selection);
  EXPECT_EQ(older.training->selection->rule, SelectionRule::kBest);
  EXPECT_TRUE(older.training->selection->candidates[1].fold_correct.empty());

  expect_format_error(
      replace(text, "\"rule\": \"one-se\"", "\"rule\": \"median\""),
      "training.selection.rule: expected \"best\", \"one-se\", \"paired-se\" or \"prefer-default\", found \"median\"");
  expect_format_error(replace(text, "5,\n", "6,\n"), "to sum to correct and total");
  expect_format_error(replace(text, "\"fold_total\": [", "\"fold_total\": [1, "), "of the same length");
}

TEST(CrfModelFile, PreferDefaultKeepsItsDefaultStrengths) {
  std::string text = file_with_selection(SelectionRule::kBest);
  EXPECT_EQ(text.find("default_strengths"), std::string::npos);
  CrfModelFile m = parse_crf_model(text, "m.json");
  SelectionResult& r = *m.training->selection;
  r.rule = SelectionRule::kPreferDefault;
  r.default_strengths = {0.01, 0.3};
  text = format_crf_model(m.model, m.training);
  const CrfModelFile back = parse_crf_model(text, "m.json");
  EXPECT_EQ(*back.training->selection, r);
  EXPECT_EQ(back.training->selection->default_strengths, (DefaultStrengths{0.01, 0.3}));
  expect_format_error(replace(text, "\"default_strengths\"", "\"defaults\""), "default_strengths: missing");
}

TEST(CrfModelFile, ALogLossSelectionKeepsItsSums) {
  std::string text = file_with_selection(SelectionRule::kBest);
  CrfModelFile m = parse_crf_model(text, "m.json");
  SelectionResult& r = *m.training->selection;
  EXPECT_EQ(r.score, SelectionScore::kAccuracy);
  r.score = SelectionScore::kLogLoss;
  r.marginal_solver = "lbp";
  r.candidates[0].log_loss_sum = 6.5;
  r.candidates[0].fold_log_loss_sum = {2.5, 4.0};
  r.candidates[1].log_loss_sum = 1.0 / 3.0;
  r.candidates[1].fold_log_loss_sum = {0.125, 1.0 / 3.0 - 0.125};
  text = format_crf_model(m.model, m.training);
  const CrfModelFile back = parse_crf_model(text, "m.json");
  EXPECT_EQ(*back.training->selection, r);
  EXPECT_EQ(back.training->selection->candidates[1].fold_log_loss_sum, r.candidates[1].fold_log_loss_sum);
  expect_format_error(replace(text, "\"score\": \"log-loss\"", "\"score\": \"brier\""),
                      "training.selection.score: expected \"accuracy\" or \"log-loss\", found \"brier\"");
  expect_format_error(replace(text, "\"log_loss_sum\": 6.5", "\"log_loss_sum\": -6.5"), "expected a number >= 0");
  expect_format_error(replace(text, "\"marginal_solver\"", "\"marginal\""), "marginal_solver: missing");
}

TEST(CrfModelFile, MissingFileIsAnError) { EXPECT_THROW(read_crf_model("/nonexistent/dir/model.json"), FormatError); }

CrfDataset small_dataset() {
  CrfDataset ds;
  ds.schema.node_types = {NodeType{"object", {"mug", "plate"}, {"volume", "height"}, false, UnaryMode::kLinear, 1e-6},
                          NodeType{"table", {"desk"}, {}, false, UnaryMode::kLinear, 1e-6}};
  ds.schema.edge_types = {EdgeType{"near", 0, 0, {"dist"}, false, {}}, EdgeType{"on", 0, 1, {}, false, {}}};
  LabelledCrfGraph g1;
  g1.group = "scene-1";
  g1.graph.nodes = {{0, {0.1, 1.0 / 3.0}, {0.2, 0.8}}, {0, {-2.5e-12, 7.0}, {}}, {1, {}, {}}};
  g1.graph.edges = {{1, 0, 0, {0.30000000000000004}}, {0, 2, 1, {}}};
  g1.labels = {1, 0, 0};
  LabelledCrfGraph g2;
  g2.group = "scene-2";
  g2.graph.nodes = {{0, {1e300, -0.0}, {}}};
  g2.labels = {0};
  ds.graphs = {g1, g2};
  return ds;
}

bool same(const CrfDataset& a, const CrfDataset& b) {
  if (a.schema.node_types.size() != b.schema.node_types.size() || a.graphs.size() != b.graphs.size()) return false;
  for (std::size_t t = 0; t < a.schema.node_types.size(); ++t)
    if (a.schema.node_types[t].name != b.schema.node_types[t].name ||
        a.schema.node_types[t].classes != b.schema.node_types[t].classes ||
        a.schema.node_types[t].features != b.schema.node_types[t].features)
      return false;
  for (std::size_t e = 0; e < a.schema.edge_types.size(); ++e)
    if (a.schema.edge_types[e].name != b.schema.edge_types[e].name ||
        a.schema.edge_types[e].first != b.schema.edge_types[e].first ||
        a.schema.edge_types[e].second != b.schema.edge_types[e].second ||
        a.schema.edge_types[e].features != b.schema.edge_types[e].features)
      return false;
  for (std::size_t g = 0; g < a.graphs.size(); ++g) {
    const auto& x = a.graphs[g];
    const auto& y = b.graphs[g];
    if (x.group != y.group || x.labels != y.labels || x.graph.nodes.size() != y.graph.nodes.size() ||
        x.graph.edges.size() != y.graph.edges.size())
      return false;
    for (std::size_t i = 0; i < x.graph.nodes.size(); ++i)
      if (x.graph.nodes[i].type != y.graph.nodes[i].type || x.graph.nodes[i].features != y.graph.nodes[i].features ||
          x.graph.nodes[i].confidence != y.graph.nodes[i].confidence)
        return false;
    for (std::size_t k = 0; k < x.graph.edges.size(); ++k)
      if (x.graph.edges[k].first != y.graph.edges[k].first || x.graph.edges[k].second != y.graph.edges[k].second ||
          x.graph.edges[k].type != y.graph.edges[k].type || x.graph.edges[k].features != y.graph.edges[k].features)
        return false;
  }
  return true;
}

TEST(CrfDatasetFile, RoundTripsExactly) {
  const CrfDataset ds = small_dataset();
  const auto path = temp_path("data.crfd");
  write_crf_dataset(path, ds);
  const CrfDataset back = read_crf_dataset(path);
  EXPECT_TRUE(same(ds, back));
  EXPECT_EQ(format_crf_dataset(back), format_crf_dataset(ds));
  std::filesystem::remove(path);
}

TEST(CrfDatasetFile, ReadsTheDocumentedExample) {
  const std::string text =
      "# two scenes\n"
      "pgm-crf-dataset 1\n"
      "node_type object classes mug plate features volume height\n"
      "edge_type near object object features dist\n"
      "\n"
      "graph kitchen\n"
      "node object mug 0.25 0.1 confidence 0.9 0.1   # a mug\n"
      "node object plate 0.5 0.02\n"
      "edge 0 1 near 0.3\n"
      "graph office\n"
      "node object mug 0.2 0.12\n";
  const CrfDataset ds = parse_crf_dataset(text, "example");
  ASSERT_EQ(ds.graphs.size(), 2u);
  EXPECT_EQ(ds.graphs[0].group, "kitchen");
  EXPECT_EQ(ds.graphs[0].labels, (std::vector<int>{0, 1}));
  EXPECT_EQ(ds.graphs[0].graph.nodes[0].confidence, (std::vector<double>{0.9, 0.1}));
  EXPECT_EQ(ds.graphs[0].graph.edges[0].features, (std::vector<double>{0.3}));
  EXPECT_EQ(ds.graphs[1].graph.nodes.size(), 1u);
}

void expect_dataset_error(const std::string& text, std::size_t line, const std::string& fragment) {
  try {
    parse_crf_dataset(text, "bad.crfd");
    FAIL() << "expected FormatError containing '" << fragment << "'";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(CrfDatasetFile, MalformedFilesNameTheLineAndProblem) {
  const std::string head =
      "pgm-crf-dataset 1\n"
      "node_type object classes mug plate features volume height\n"
      "edge_type near object object features dist\n"
      "graph s\n"
      "node object mug 1 2\n";
  expect_dataset_error("", 1, "expected the header");
  expect_dataset_error("pgm-crf-dataset 2\n", 1, "unsupported dataset format version");
  expect_dataset_error(head + "node object mug 1\n", 6, "1 features");
  expect_dataset_error(head + "node object cup 1 2\n", 6, "unknown class 'cup'");
  expect_dataset_error(head + "node object mug 1 x\n", 6, "expected a number");
  expect_dataset_error(head + "node object mug 1 2 confidence 0.5\n", 6, "1 confidences");
  expect_dataset_error(head + "node object mug 1 2 confidence 0.5 -0.5\n", 6, "negative confidence");
  expect_dataset_error(head + "edge 0 1 near 0.5\n", 6, "out of range");
  expect_dataset_error(head + "edge 0 0 near 0.5\n", 6, "to itself");
  expect_dataset_error(head + "node object mug 1 2\nedge 0 1 far 0.5\n", 7, "unknown edge type 'far'");
  expect_dataset_error(head + "node object mug 1 2\nedge 0 1 near\n", 7, "0 features");
  expect_dataset_error(head + "node object mug nan 2\n", 6, "not finite");
  expect_dataset_error(head + "vertex 1\n", 6, "unknown record 'vertex'");
  expect_dataset_error("pgm-crf-dataset 1\nnode object mug 1 2\n", 2, "before the first 'graph'");
  expect_dataset_error("pgm-crf-dataset 1\nnode_type o classes a a features\n", 2, "listed twice");
  expect_dataset_error(head + "node_type late classes a features\n", 6, "after the first graph");
}

TEST(CrfDataset, ConvertsToModelTypesByNameAndDropsUnknownEdgeTypes) {
  const CrfDataset ds = small_dataset();
  // The model lists the node types in the other order and has only one edge type.
  CrfModel m({ds.schema.node_types[1], ds.schema.node_types[0]}, {EdgeType{"near", 1, 1, {"dist"}, true, {}}});
  std::size_t dropped = 0;
  const auto graphs = to_model_types(ds, m, &dropped);
  EXPECT_EQ(dropped, 1u);
  EXPECT_EQ(graphs[0].graph.nodes[0].type, 1);
  EXPECT_EQ(graphs[0].graph.nodes[2].type, 0);
  ASSERT_EQ(graphs[0].graph.edges.size(), 1u);
  EXPECT_EQ(graphs[0].graph.edges[0].type, 0);
  for (const auto& g : graphs) EXPECT_NO_THROW(validate(m, g));
  CrfModel wrong({NodeType{"object", {"mug", "cup"}, {"volume", "height"}, false, UnaryMode::kLinear, 1e-6},
                  ds.schema.node_types[1]},
                 {});
  EXPECT_THROW(to_model_types(ds, wrong), ModelError);
  EXPECT_TRUE(drop_edges(graphs)[0].graph.edges.empty());
}

TEST(CrfDatasetFile, AQuestionMarkClassReadsAndWritesAsUnlabelled) {
  const std::string text =
      "pgm-crf-dataset 1\n"
      "node_type object classes mug plate features volume\n"
      "graph kitchen\n"
      "node object ? 0.25 confidence 0.9 0.1\n"
      "node object plate 0.5\n"
      "graph new-scene\n"
      "node object ? 0.2\n";
  const CrfDataset ds = parse_crf_dataset(text, "unlabelled.crfd");
  ASSERT_EQ(ds.graphs.size(), 2u);
  EXPECT_EQ(ds.graphs[0].labels, (std::vector<int>{kUnlabelled, 1}));
  EXPECT_EQ(ds.graphs[1].labels, (std::vector<int>{kUnlabelled}));
  EXPECT_EQ(count_unlabelled(ds.graphs), 2u);
  const std::string written = format_crf_dataset(ds);
  EXPECT_NE(written.find("node object ? 0.25 confidence 0.9 0.1\n"), std::string::npos) << written;
  EXPECT_NE(written.find("node object ? 0.2\n"), std::string::npos) << written;
  const CrfDataset back = parse_crf_dataset(written);
  EXPECT_TRUE(same(ds, back));

  const auto path = temp_path("unlabelled.crfd");
  write_crf_dataset(path, ds);
  EXPECT_TRUE(same(read_crf_dataset(path), ds));
  std::filesystem::remove(path);
}

TEST(CrfDatasetFile, AQuestionMarkIsNoClassName) {
  expect_dataset_error("pgm-crf-dataset 1\nnode_type o classes a ? features\n", 2, "'?' is not a class name");
  CrfDataset ds = small_dataset();
  ds.schema.node_types[0].classes[1] = "?";
  EXPECT_THROW(format_crf_dataset(ds), FormatError);
  ds = small_dataset();
  ds.graphs[0].labels[0] = -2;
  EXPECT_THROW(format_crf_dataset(ds), FormatError);
}

TEST(CrfDataset, ValidationAcceptsUnlabelledNodesOnlyWhenAsked) {
  const CrfDataset ds = small_dataset();
  CrfModel m(ds.schema.node_types, ds.schema.edge_types);
  LabelledCrfGraph g = ds.graphs[0];
  g.labels[1] = kUnlabelled;
  EXPECT_NO_THROW(validate(m, g, UnlabelledNodes::kAccept));
  try {
    validate(m, g);
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("node 1 has no class ('?')"), std::string::npos) << e.what();
  }
  g.labels[1] = 2;  // out of range either way
  EXPECT_THROW(validate(m, g, UnlabelledNodes::kAccept), ModelError);
  EXPECT_THROW(validate(m, g, UnlabelledNodes::kReject), ModelError);
}

TEST(CrfDataset, RequireLabelledNamesTheGraphAndNode) {
  CrfDataset ds = small_dataset();
  EXPECT_NO_THROW(require_labelled(ds.graphs, "train.crfd"));
  EXPECT_EQ(count_unlabelled(ds.graphs), 0u);
  ds.graphs[1].labels[0] = kUnlabelled;
  try {
    require_labelled(ds.graphs, "train.crfd");
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()),
              "train.crfd: graph 1 (group 'scene-2'), node 0 has no class ('?'); training needs every node labelled");
  }
}

}  // namespace
}  // namespace pgm
