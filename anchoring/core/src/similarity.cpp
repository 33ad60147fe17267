#include "anchoring/similarity.hpp"

#include <linear.h>

#include <array>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "pgm/enum_names.hpp"
#include "pgm/errors.hpp"

namespace anchoring {
namespace {

constexpr double kDifferentLabel = 1.0;
constexpr double kSameLabel = -1.0;

// liblinear reports progress through a global print function; the library
// must not write to stdout.
void silent_print(const char*) {}

struct ModelDeleter {
  void operator()(model* m) const {
    if (m != nullptr) free_and_destroy_model(&m);
  }
};

double ratio(int num, int den) { return den == 0 ? 0.0 : static_cast<double>(num) / den; }

}  // namespace

namespace {

constexpr pgm::EnumName<SvmLoss> kSvmLossNames[] = {{SvmLoss::kL2LossDual, "l2loss"}, {SvmLoss::kL1LossDual, "l1loss"}};

}  // namespace

std::string to_string(SvmLoss l) { return std::string(pgm::name_of(kSvmLossNames, l, "l1loss")); }

SvmLoss parse_svm_loss(std::string_view name) {
  return pgm::parse_name<pgm::OptionsError>(kSvmLossNames, name, "svm loss", pgm::kExpectedFoundMessage);
}

void SimilarityTrainingOptions::validate() const {
  if (!(c > 0.0) || !std::isfinite(c)) throw pgm::OptionsError("SimilarityTrainingOptions.c must be > 0");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    throw pgm::OptionsError("SimilarityTrainingOptions.tolerance must be > 0");
  }
}

double SimilarityReport::accuracy() const {
  return ratio(same_correct + different_correct, same_total + different_total);
}
double SimilarityReport::precision_same() const {
  return ratio(same_correct, same_correct + (different_total - different_correct));
}
double SimilarityReport::recall_same() const { return ratio(same_correct, same_total); }
double SimilarityReport::f1_same() const {
  const double p = precision_same(), r = recall_same();
  return p + r == 0.0 ? 0.0 : 2.0 * p * r / (p + r);
}

SimilarityModel::SimilarityModel(features::SimilarityFeatureSet feature_set, int num_categories,
                                 std::vector<double> mean, std::vector<double> scale, std::vector<double> normal,
                                 double offset)
    : feature_set_(feature_set),
      num_categories_(num_categories),
      mean_(std::move(mean)),
      scale_(std::move(scale)),
      normal_(std::move(normal)),
      offset_(offset) {
  const auto n = static_cast<std::size_t>(features::similarity_feature_count(feature_set, num_categories));
  if (num_categories < 1) throw std::invalid_argument("similarity model: num_categories must be >= 1");
  if (mean_.size() != n || scale_.size() != n || normal_.size() != n) {
    throw std::invalid_argument("similarity model: feature set " + features::to_string(feature_set) + " with " +
                                std::to_string(num_categories) + " categories has " + std::to_string(n) +
                                " features; mean/scale/normal sizes differ");
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(mean_[k]) || !(scale_[k] > 0.0) || !std::isfinite(scale_[k]) || !std::isfinite(normal_[k])) {
      throw std::invalid_argument("similarity model: feature " + std::to_string(k) +
                                  " needs a finite mean, a positive finite scale and a finite weight");
    }
  }
  if (!std::isfinite(offset_)) throw std::invalid_argument("similarity model: offset must be finite");
}

SimilarityModel SimilarityModel::train(std::span<const SimilaritySample> samples, int num_categories,
                                       const SimilarityTrainingOptions& options) {
  options.validate();
  const int n = features::similarity_feature_count(options.feature_set, num_categories);
  const auto nf = static_cast<std::size_t>(n);
  int same = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].features.size() != nf) {
      throw std::invalid_argument("similarity training: sample " + std::to_string(i) + " has " +
                                  std::to_string(samples[i].features.size()) + " features, feature set " +
                                  features::to_string(options.feature_set) + " needs " + std::to_string(n));
    }
    same += samples[i].same ? 1 : 0;
  }
  const int different = static_cast<int>(samples.size()) - same;
  if (same == 0 || different == 0) {
    throw std::invalid_argument(
        "similarity training needs both \"same object\" and \"different object\" pairs (found " + std::to_string(same) +
        " same, " + std::to_string(different) + " different)");
  }
  // Standardisation: mean and population standard deviation per feature.
  std::vector<double> mean(nf, 0.0), scale(nf, 0.0);
  for (const auto& s : samples)
    for (std::size_t k = 0; k < nf; ++k) mean[k] += s.features[k];
  for (auto& m : mean) m /= static_cast<double>(samples.size());
  for (const auto& s : samples)
    for (std::size_t k = 0; k < nf; ++k) scale[k] += (s.features[k] - mean[k]) * (s.features[k] - mean[k]);
  for (auto& v : scale) {
    v = std::sqrt(v / static_cast<double>(samples.size()));
    if (!(v > 1e-12) || !std::isfinite(v)) v = 1.0;
  }

  // liblinear problem: n features (1-based indices) plus the bias feature
  // n + 1, each row terminated by index -1.
  const std::size_t rows = samples.size();
  std::vector<feature_node> nodes(rows * (nf + 2));
  std::vector<feature_node*> x(rows);
  std::vector<double> y(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    feature_node* row = nodes.data() + i * (nf + 2);
    for (std::size_t k = 0; k < nf; ++k) {
      row[k].index = static_cast<int>(k) + 1;
      row[k].value = (samples[i].features[k] - mean[k]) / scale[k];
    }
    row[nf].index = n + 1;
    row[nf].value = 1.0;
    row[nf + 1].index = -1;
    row[nf + 1].value = 0.0;
    x[i] = row;
    y[i] = samples[i].same ? kSameLabel : kDifferentLabel;
  }
  problem prob{};
  prob.l = static_cast<int>(rows);
  prob.n = n + 1;
  prob.y = y.data();
  prob.x = x.data();
  prob.bias = 1.0;

  std::array<int, 2> weight_label{static_cast<int>(kSameLabel), static_cast<int>(kDifferentLabel)};
  std::array<double, 2> weight{1.0, 1.0};
  if (options.balance_classes) {
    weight[0] = static_cast<double>(rows) / (2.0 * same);
    weight[1] = static_cast<double>(rows) / (2.0 * different);
  }
  parameter param{};
  param.solver_type = options.loss == SvmLoss::kL2LossDual ? L2R_L2LOSS_SVC_DUAL : L2R_L1LOSS_SVC_DUAL;
  param.eps = options.tolerance;
  param.C = options.c;
  param.nr_weight = 2;
  param.weight_label = weight_label.data();
  param.weight = weight.data();
  param.p = 0.1;
  param.init_sol = nullptr;
  if (const char* err = check_parameter(&prob, &param)) {
    throw std::invalid_argument(std::string("similarity training: liblinear rejected the parameters: ") + err);
  }
  set_print_string_function(&silent_print);
  const std::unique_ptr<model, ModelDeleter> m(::train(&prob, &param));
  // The decision value is positive for the first label liblinear saw.
  const double sign = m->label[0] == static_cast<int>(kDifferentLabel) ? 1.0 : -1.0;
  std::vector<double> w(nf);
  double norm2 = 0.0;
  for (std::size_t k = 0; k < nf; ++k) {
    w[k] = sign * get_decfun_coef(m.get(), static_cast<int>(k) + 1, 0);
    norm2 += w[k] * w[k];
  }
  // The bias is liblinear's feature n + 1 (value prob.bias).
  double b = sign * get_decfun_bias(m.get(), 0);
  const double norm = std::sqrt(norm2);
  if (norm > 0.0) {
    for (auto& v : w) v /= norm;
    b /= norm;
  }
  return SimilarityModel(options.feature_set, num_categories, std::move(mean), std::move(scale), std::move(w), b);
}

double SimilarityModel::similarity(std::span<const double> raw) const {
  double s = offset_;
  for (std::size_t k = 0; k < normal_.size(); ++k) s += normal_[k] * (raw[k] - mean_[k]) / scale_[k];
  return s;
}

double SimilarityModel::similarity(const features::SimilarityObject& x, const features::SimilarityObject& a) const {
  std::array<double, 64> buffer;
  const std::size_t n = normal_.size();
  if (n <= buffer.size()) {
    features::similarity_features(feature_set_, x, a, std::span<double>(buffer.data(), n));
    return similarity(std::span<const double>(buffer.data(), n));
  }
  std::vector<double> f(n);
  features::similarity_features(feature_set_, x, a, f);
  return similarity(f);
}

double SimilarityModel::distance_bound(double threshold) const {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  const std::size_t n = normal_.size();
  if (n == 0 || !(normal_[0] > 0.0) || !std::isfinite(threshold)) return kNone;
  // s = offset + sum_k w_k (f_k - m_k) / s_k: each other feature at its least
  // value 0 (needs w_k >= 0), and the distance solved for s = threshold.
  double rest = offset_;
  for (std::size_t k = 1; k < n; ++k) {
    if (!(normal_[k] >= 0.0)) return kNone;
    rest += normal_[k] * (0.0 - mean_[k]) / scale_[k];
  }
  double d0 = mean_[0] + scale_[0] * (threshold - rest) / normal_[0];
  if (!std::isfinite(d0)) return kNone;
  d0 = std::max(d0, 0.0) * (1.0 + 1e-9) + 1e-12;
  // The analytic value, checked (and moved up if rounding needs it) against
  // the sum as similarity() adds it, with every other feature 0: that sum
  // only grows with any feature of a nonnegative weight.
  std::vector<double> raw(n, 0.0);
  for (int step = 0; step < 64; ++step) {
    raw[0] = d0;
    if (similarity(std::span<const double>(raw)) >= threshold) return d0;
    d0 = d0 * (1.0 + 1e-6) + 1e-9;
  }
  return kNone;
}

SimilarityReport SimilarityModel::evaluate(std::span<const SimilaritySample> samples) const {
  SimilarityReport r;
  for (const auto& s : samples) {
    const bool says_same = similarity(s.features) < 0.0;
    if (s.same) {
      ++r.same_total;
      r.same_correct += says_same ? 1 : 0;
    } else {
      ++r.different_total;
      r.different_correct += says_same ? 0 : 1;
    }
  }
  return r;
}

nlohmann::json SimilarityModel::to_json() const {
  return nlohmann::json{{"feature_set", features::to_string(feature_set_)},
                        {"num_categories", num_categories_},
                        {"mean", mean_},
                        {"scale", scale_},
                        {"normal", normal_},
                        {"offset", offset_}};
}

SimilarityModel SimilarityModel::from_json(const nlohmann::json& j, const std::string& where) {
  auto field = [&](const char* name) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(name)) {
      throw SimilarityFormatError(where + "." + name + ": missing");
    }
    return j.at(name);
  };
  try {
    const auto set = features::parse_similarity_feature_set(field("feature_set").get<std::string>());
    return SimilarityModel(set, field("num_categories").get<int>(), field("mean").get<std::vector<double>>(),
                           field("scale").get<std::vector<double>>(), field("normal").get<std::vector<double>>(),
                           field("offset").get<double>());
  } catch (const SimilarityFormatError&) {
    throw;
  } catch (const std::exception& e) {
    throw SimilarityFormatError(where + ": " + e.what());
  }
}

}  // namespace anchoring
