#pragma once
// Object-anchor similarity (Section 4.2.1): a linear SVM over a chosen set of
// the Table 1 features ((a)-(d) of Section 5.3.1). The similarity s(x, a) is
// the signed distance of the pair's standardised feature vector to the SVM's
// hyperplane in Hesse normal form: negative means "same object", 0 is the
// decision boundary, larger means less similar. Trained with liblinear.

#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "features/similarity_features.hpp"

namespace anchoring {

/// One labelled object-anchor pair: its raw Table 1 features (in the order of
/// features::similarity_feature_names) and whether both are the same object.
struct SimilaritySample {
  std::vector<double> features;
  bool same = false;
  /// Scene the pair comes from (for leave-one-scene-out evaluation).
  std::string group;
};

enum class SvmLoss {
  kL2LossDual,  // liblinear L2R_L2LOSS_SVC_DUAL: squared hinge loss (liblinear's default)
  kL1LossDual,  // liblinear L2R_L1LOSS_SVC_DUAL: hinge loss (the standard SVM)
};
std::string to_string(SvmLoss l);
/// Parses "l2loss" / "l1loss"; throws pgm::OptionsError otherwise.
SvmLoss parse_svm_loss(std::string_view name);

struct SimilarityTrainingOptions {
  features::SimilarityFeatureSet feature_set = features::SimilarityFeatureSet::kA;
  /// SVM cost parameter C (> 0): larger fits the training pairs more closely.
  double c = 1.0;
  SvmLoss loss = SvmLoss::kL2LossDual;
  /// liblinear's stopping tolerance (> 0).
  double tolerance = 0.01;
  /// Weight the classes inversely to their frequency; "different" pairs
  /// outnumber "same" pairs about 7 : 1 in the paper's data (Table 4). The
  /// paper does not say it weighted them; off by default.
  bool balance_classes = false;
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

/// Counts of a classification of labelled pairs by the sign of s.
struct SimilarityReport {
  int same_total = 0, different_total = 0;
  int same_correct = 0, different_correct = 0;  // s < 0 for same, s >= 0 for different
  double accuracy() const;
  double precision_same() const;
  double recall_same() const;
  double f1_same() const;
};

/// Thrown when a stored similarity model is malformed; names the field.
class SimilarityFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SimilarityModel {
 public:
  /// An untrained model (trained() is false).
  SimilarityModel() = default;
  /// A model from its parts: `mean`, `scale` (> 0) and `normal` (unit length
  /// or zero) have one entry per feature of `feature_set` for
  /// `num_categories` categories. s = normal . ((f - mean) / scale) + offset.
  /// Throws std::invalid_argument on inconsistent sizes or values.
  SimilarityModel(features::SimilarityFeatureSet feature_set, int num_categories, std::vector<double> mean,
                  std::vector<double> scale, std::vector<double> normal, double offset);

  /// Trains the SVM on `samples` (raw features of `options.feature_set` for
  /// `num_categories` categories): standardises each feature (mean, population
  /// standard deviation; 1 when constant), trains liblinear with a bias term
  /// and turns the decision function into Hesse normal form with the sign
  /// chosen so that negative means "same". Throws std::invalid_argument when
  /// the samples have the wrong size or lack one of the two classes.
  static SimilarityModel train(std::span<const SimilaritySample> samples, int num_categories,
                               const SimilarityTrainingOptions& options = {});

  bool trained() const { return !normal_.empty(); }
  features::SimilarityFeatureSet feature_set() const { return feature_set_; }
  int num_categories() const { return num_categories_; }
  int num_features() const { return static_cast<int>(normal_.size()); }
  const std::vector<double>& mean() const { return mean_; }
  const std::vector<double>& scale() const { return scale_; }
  /// Unit normal of the hyperplane in standardised feature space and the
  /// signed offset: s = normal . z + offset.
  const std::vector<double>& normal() const { return normal_; }
  double offset() const { return offset_; }

  /// s for raw features (num_features() entries).
  double similarity(std::span<const double> raw_features) const;
  /// s(x, a) for an object and an anchor (Section 4.2.1: the anchor stores
  /// the box and confidence vector the features need). No allocation for up
  /// to 64 features.
  double similarity(const features::SimilarityObject& x, const features::SimilarityObject& a) const;

  /// A centre distance d0 such that every pair whose box centres are at
  /// least d0 apart has s(x, a) >= `threshold` as similarity() computes it,
  /// or +infinity when the model gives no such bound. The centre distance is
  /// feature 0 of every feature set and the other features are never
  /// negative, so with a positive weight on the distance and no negative
  /// weight on another feature, s is at least its value for the distance
  /// alone with every other feature 0; each step of that sum rounds
  /// monotonically, and d0 is checked against similarity() itself. The
  /// frame pipeline gates pairs by it: the assignment accepts no pair at or
  /// above the threshold, so those pairs' features need not be computed.
  double distance_bound(double threshold) const;

  /// Classification of `samples` by the sign of s (Table 4).
  SimilarityReport evaluate(std::span<const SimilaritySample> samples) const;

  nlohmann::json to_json() const;
  /// Throws SimilarityFormatError naming the field (prefixed by `where`).
  static SimilarityModel from_json(const nlohmann::json& j, const std::string& where = "similarity");

 private:
  features::SimilarityFeatureSet feature_set_ = features::SimilarityFeatureSet::kA;
  int num_categories_ = 0;
  std::vector<double> mean_, scale_, normal_;
  double offset_ = 0.0;
};

}  // namespace anchoring
