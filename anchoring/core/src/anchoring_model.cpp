#include "anchoring/anchoring_model.hpp"
#include "pgm/output_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "anchoring/scene_features.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/enum_names.hpp"

namespace anchoring {

namespace {

constexpr pgm::EnumName<CrfSharing> kCrfSharingNames[] = {{CrfSharing::kPaper, "paper"},
                                                          {CrfSharing::kCooccurrence, "cooccurrence"}};

}  // namespace

std::string to_string(CrfSharing s) { return std::string(pgm::name_of(kCrfSharingNames, s)); }

CrfSharing parse_crf_sharing(const std::string& name) {
  return pgm::parse_name<std::invalid_argument>(kCrfSharingNames, name, "CRF sharing");
}

pgm::CrfModel make_crf_model(const std::vector<std::string>& categories, pgm::UnaryMode unary_mode,
                             CrfSharing sharing) {
  pgm::CrfSchema schema = scene_schema(categories);
  schema.node_types[0].bias = false;
  schema.node_types[0].unary_mode = unary_mode;
  pgm::EdgeType& et = schema.edge_types[0];
  et.bias = true;
  if (sharing == CrfSharing::kCooccurrence) {
    et.ties.assign(static_cast<std::size_t>(et.num_effective_features()), pgm::WeightTie{pgm::TieKind::kPotts, -1});
    et.ties.back() = pgm::WeightTie{pgm::TieKind::kSymmetric, -1};
  }
  return pgm::CrfModel(schema.node_types, schema.edge_types);
}

std::string format_anchoring_model(const AnchoringModel& model) {
  nlohmann::json j;
  j["format"] = "anchoring-model";
  j["version"] = kAnchoringModelVersion;
  j["categories"] = model.categories;
  j["context_range"] = model.context_range;
  j["gating_radius"] = model.gating_radius;
  j["crf"] = nlohmann::json::parse(pgm::format_crf_model(model.crf, model.crf_training));
  j["similarity"] = model.similarity.to_json();
  return j.dump(1) + "\n";
}

AnchoringModel parse_anchoring_model(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw AnchoringModelError(source + ": not valid JSON: " + e.what());
  }
  auto need = [&](const char* name) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(name)) throw AnchoringModelError(source + ": field \"" + name + "\" is missing");
    return j.at(name);
  };
  if (!need("format").is_string() || need("format").get<std::string>() != "anchoring-model") {
    throw AnchoringModelError(source + ": field \"format\" must be \"anchoring-model\"");
  }
  if (!need("version").is_number_integer() || need("version").get<int>() != kAnchoringModelVersion) {
    throw AnchoringModelError(source + ": field \"version\": expected " + std::to_string(kAnchoringModelVersion));
  }
  AnchoringModel m;
  try {
    m.categories = need("categories").get<std::vector<std::string>>();
    m.context_range = need("context_range").get<double>();
    m.gating_radius = need("gating_radius").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw AnchoringModelError(source + ": categories / context_range / gating_radius: " + e.what());
  }
  if (m.categories.empty()) throw AnchoringModelError(source + ": field \"categories\" is empty");
  if (!(m.context_range >= 0.0) || !std::isfinite(m.context_range)) {
    throw AnchoringModelError(source + ": field \"context_range\" must be a finite number >= 0");
  }
  if (!(m.gating_radius > 0.0)) throw AnchoringModelError(source + ": field \"gating_radius\" must be > 0");
  pgm::CrfModelFile crf = pgm::parse_crf_model(need("crf").dump(), source + ": crf");
  m.crf = std::move(crf.model);
  m.crf_training = std::move(crf.training);
  if (m.crf.num_node_types() < 1 || m.crf.node_type(0).classes != m.categories) {
    throw AnchoringModelError(source + ": crf.node_types[0].classes differ from \"categories\"");
  }
  try {
    m.similarity = SimilarityModel::from_json(need("similarity"), "similarity");
  } catch (const SimilarityFormatError& e) {
    throw AnchoringModelError(source + ": " + e.what());
  }
  if (m.similarity.num_categories() != static_cast<int>(m.categories.size())) {
    throw AnchoringModelError(source + ": similarity.num_categories differs from the number of categories");
  }
  return m;
}

void write_anchoring_model(const std::filesystem::path& path, const AnchoringModel& model) {
  const std::string text = format_anchoring_model(model);
  try {
    pgm::write_output_file(path, [&](std::ostream& out) { out << text; });
  } catch (const std::runtime_error& e) {
    throw AnchoringModelError(e.what());
  }
}

AnchoringModel read_anchoring_model(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw AnchoringModelError(path.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_anchoring_model(ss.str(), path.string());
}

}  // namespace anchoring
