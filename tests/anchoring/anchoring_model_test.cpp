#include "pgm/output_file.hpp"
#include "anchoring/anchoring_model.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include <gtest/gtest.h>

#include "anchoring/scene_features.hpp"

namespace anchoring {
namespace {

AnchoringModel example_model() {
  AnchoringModel m;
  m.categories = {"mug", "fork", "dish"};
  m.crf = make_crf_model(m.categories);
  std::mt19937 rng(3);
  std::normal_distribution<double> w(0.0, 1.0);
  std::vector<double> p(static_cast<std::size_t>(m.crf.num_parameters()));
  for (auto& v : p) v = w(rng);
  m.crf.set_parameters(p);
  m.similarity =
      SimilarityModel(features::SimilarityFeatureSet::kA, 3, {0.1, 0.2}, {0.5, 0.7}, {0.6, 0.8}, -0.123456789);
  m.context_range = 0.55;
  m.gating_radius = 0.8;
  return m;
}

TEST(AnchoringModel, CrfHasThePapersWeightCount) {
  // 9 categories: 7 x 9 unary + 6 x 81 pairwise = 549 (Section 4.3.3).
  const std::vector<std::string> cats{"a", "b", "c", "d", "e", "f", "g", "h", "i"};
  const pgm::CrfModel crf = make_crf_model(cats);
  EXPECT_EQ(crf.num_node_parameters(), 63);
  EXPECT_EQ(crf.num_edge_parameters(), 486);
  EXPECT_EQ(crf.node_type(0).unary_mode, pgm::UnaryMode::kConfidenceScaled);
  EXPECT_EQ(crf.edge_type(0).name, kObjectEdgeType);
}

TEST(AnchoringModel, RoundTripsThroughAFileBitForBit) {
  const AnchoringModel m = example_model();
  const auto path = std::filesystem::path(::testing::TempDir()) /
                    ("anchoring_model_roundtrip_" + std::to_string(::getpid()) + ".json");
  write_anchoring_model(path, m);
  const AnchoringModel back = read_anchoring_model(path);
  EXPECT_EQ(back.categories, m.categories);
  EXPECT_TRUE(back.crf == m.crf);
  EXPECT_EQ(back.similarity.normal(), m.similarity.normal());
  EXPECT_EQ(back.similarity.offset(), m.similarity.offset());
  EXPECT_EQ(back.context_range, 0.55);
  EXPECT_EQ(back.gating_radius, 0.8);
  EXPECT_FALSE(std::filesystem::exists(pgm::temporary_path_for(path)));
}

TEST(AnchoringModel, MalformedFilesNameTheProblem) {
  const std::string good = format_anchoring_model(example_model());
  auto message = [](const std::string& text) {
    try {
      parse_anchoring_model(text, "m.json");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{").find("m.json: not valid JSON"), std::string::npos);
  nlohmann::json j = nlohmann::json::parse(good);
  j["version"] = 2;
  EXPECT_NE(message(j.dump()).find("version"), std::string::npos);
  j = nlohmann::json::parse(good);
  j.erase("similarity");
  EXPECT_NE(message(j.dump()).find("\"similarity\" is missing"), std::string::npos);
  j = nlohmann::json::parse(good);
  j["categories"] = {"mug", "fork", "knife"};
  EXPECT_NE(message(j.dump()).find("classes differ"), std::string::npos);
  j = nlohmann::json::parse(good);
  j["similarity"]["scale"][1] = 0.0;
  EXPECT_NE(message(j.dump()).find("similarity"), std::string::npos);
  EXPECT_THROW(read_anchoring_model("/nonexistent/model.json"), AnchoringModelError);
}

}  // namespace
}  // namespace anchoring
