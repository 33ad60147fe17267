#include "features/similarity_features.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include "features/pairwise_features.hpp"
#include "features/unary_features.hpp"
#include "pgm/enum_names.hpp"

namespace features {

namespace {

double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

bool has_norm(SimilarityFeatureSet s) {
  return s == SimilarityFeatureSet::kA || s == SimilarityFeatureSet::kC || s == SimilarityFeatureSet::kAll;
}
bool has_vector(SimilarityFeatureSet s) {
  return s == SimilarityFeatureSet::kB || s == SimilarityFeatureSet::kD || s == SimilarityFeatureSet::kAll;
}
bool has_additional(SimilarityFeatureSet s) {
  return s == SimilarityFeatureSet::kC || s == SimilarityFeatureSet::kD || s == SimilarityFeatureSet::kAll;
}

constexpr pgm::EnumName<SimilarityFeatureSet> kFeatureSetNames[] = {
    {SimilarityFeatureSet::kA, "a"}, {SimilarityFeatureSet::kB, "b"},     {SimilarityFeatureSet::kC, "c"},
    {SimilarityFeatureSet::kD, "d"}, {SimilarityFeatureSet::kAll, "all"},
};
constexpr pgm::NameMessage kFeatureSetMessage{"unknown {what} '{text}' (expected one of: {names})", "", ", "};

constexpr std::string_view kAdditionalNames[5] = {"diff_h_area", "diff_h_elong", "diff_v_area", "diff_v_elong",
                                                  "volume_ratio"};

}  // namespace

std::string to_string(SimilarityFeatureSet set) { return std::string(pgm::name_of(kFeatureSetNames, set, "all")); }

SimilarityFeatureSet parse_similarity_feature_set(std::string_view name) {
  // "(A)", " a " and "A" all name set a.
  std::string s;
  for (char ch : name) {
    if (ch == '(' || ch == ')' || std::isspace(static_cast<unsigned char>(ch))) continue;
    s.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
  }
  if (const auto set = pgm::find_name(kFeatureSetNames, s)) return *set;
  throw std::invalid_argument(
      pgm::name_error_message(kFeatureSetNames, name, "similarity feature set", kFeatureSetMessage));
}

int similarity_feature_count(SimilarityFeatureSet set, int num_categories) {
  return 1 + (has_norm(set) ? 1 : 0) + (has_vector(set) ? std::max(num_categories, 0) : 0) +
         (has_additional(set) ? 5 : 0);
}

std::vector<std::string> similarity_feature_names(SimilarityFeatureSet set,
                                                  std::span<const std::string> category_names) {
  std::vector<std::string> names;
  names.emplace_back("distance");
  if (has_norm(set)) names.emplace_back("diff_object_types_norm");
  if (has_vector(set)) {
    for (const auto& c : category_names) names.push_back("diff_object_types_" + c);
  }
  if (has_additional(set)) {
    for (auto n : kAdditionalNames) names.emplace_back(n);
  }
  return names;
}

void similarity_features(SimilarityFeatureSet set, const SimilarityObject& x1, const SimilarityObject& x2,
                         std::span<double> out) {
  const Eigen::Index k = x1.confidence.size();
  if (x2.confidence.size() != k) {
    throw std::invalid_argument("similarity_features: confidence vectors differ in length (" + std::to_string(k) +
                                " vs " + std::to_string(x2.confidence.size()) + ")");
  }
  const auto expected = static_cast<std::size_t>(similarity_feature_count(set, static_cast<int>(k)));
  if (out.size() != expected) {
    throw std::invalid_argument("similarity_features: output has " + std::to_string(out.size()) +
                                " entries, the feature set needs " + std::to_string(expected));
  }
  std::size_t i = 0;
  out[i++] = finite_or_zero((x1.box.center - x2.box.center).norm());
  if (has_norm(set)) out[i++] = finite_or_zero((x1.confidence - x2.confidence).norm());
  if (has_vector(set)) {
    for (Eigen::Index c = 0; c < k; ++c) {
      const double d = x1.confidence[c] - x2.confidence[c];
      out[i++] = finite_or_zero(d * d);
    }
  }
  if (has_additional(set)) {
    UnaryFeatureVector u1;
    UnaryFeatureVector u2;
    box_shape_features(x1.box, u1);
    box_shape_features(x2.box, u2);
    const auto sq = [](double d) { return finite_or_zero(d * d); };
    out[i++] = sq(u1[kAreaH] - u2[kAreaH]);
    out[i++] = sq(u1[kElongH] - u2[kElongH]);
    out[i++] = sq(u1[kAreaV] - u2[kAreaV]);
    out[i++] = sq(u1[kElongV] - u2[kElongV]);
    out[i++] = finite_or_zero(std::max(u1[kVolume], kMinVolume) / std::max(u2[kVolume], kMinVolume));
  }
}

Eigen::VectorXd similarity_features(SimilarityFeatureSet set, const SimilarityObject& x1, const SimilarityObject& x2) {
  if (x1.confidence.size() != x2.confidence.size()) {
    similarity_features(set, x1, x2, std::span<double>{});  // throws the size error
  }
  Eigen::VectorXd v(similarity_feature_count(set, static_cast<int>(x1.confidence.size())));
  similarity_features(set, x1, x2, std::span<double>(v.data(), static_cast<std::size_t>(v.size())));
  return v;
}

}  // namespace features
