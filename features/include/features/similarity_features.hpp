#pragma once
// The object-anchor similarity features of the paper's Table 1 (Section
// 4.2.1) and the four feature sets (a)-(d) compared in Section 5.3.1.
//
// The features of a pair (x1, x2) of observations, each a box (centroid =
// box centre) and a confidence vector over the K object categories
// (Section 4.3.3), in this order within every set:
//   distance                    |p1 - p2| (3-D, Euclidean)                 m
//   diff_object_types_norm      |c1 - c2| (Euclidean norm)                 1
//   diff_object_types_<cat>     (c1[i] - c2[i])^2, one per category i      1
//   diff_h_area                 (area_h(x1) - area_h(x2))^2                m^4
//   diff_h_elong                (elong_h(x1) - elong_h(x2))^2              1
//   diff_v_area                 (area_v(x1) - area_v(x2))^2                m^4
//   diff_v_elong                (elong_v(x1) - elong_v(x2))^2              1
//   volume_ratio                volume(x1) / volume(x2)                    1
// area_h, area_v, elong_h, elong_v and volume are the Table 2 unary features
// (unary_features.hpp, with its floors for tiny sides); volume_ratio floors
// both volumes at kMinVolume like the pairwise feature. Every feature but
// volume_ratio is symmetric in (x1, x2); volume_ratio becomes its reciprocal.
//
// The sets (Section 5.3.1):
//   (a) kA    distance, diff_object_types_norm
//   (b) kB    distance, diff_object_types_<cat> for every category
//   (c) kC    (a) + diff_h_area, diff_h_elong, diff_v_area, diff_v_elong, volume_ratio
//   (d) kD    (b) + the same five additional features
//   kAll      every Table 1 feature (distance, norm, vector, the five additional)
// All results are finite for finite input.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "features/oriented_box.hpp"

namespace features {

enum class SimilarityFeatureSet { kA, kB, kC, kD, kAll };

/// "a", "b", "c", "d", "all".
std::string to_string(SimilarityFeatureSet set);
/// Parses a name printed by to_string (case-insensitive; "(a)" is accepted
/// too); throws std::invalid_argument listing the known names.
SimilarityFeatureSet parse_similarity_feature_set(std::string_view name);

/// Number of features of `set` for K = num_categories categories.
int similarity_feature_count(SimilarityFeatureSet set, int num_categories);

/// Feature names of `set`, in output order; the per-category features are
/// named diff_object_types_<category name>.
std::vector<std::string> similarity_feature_names(SimilarityFeatureSet set,
                                                  std::span<const std::string> category_names);

/// One side of a similarity pair: a box and its confidence vector (one entry
/// per category, not necessarily normalised). Non-owning.
struct SimilarityObject {
  const OrientedBox& box;
  Eigen::Ref<const Eigen::VectorXd> confidence;
};

/// Fills `out` (exactly similarity_feature_count(set, K) entries, K the
/// length of both confidence vectors) with the features of the pair (x1, x2).
/// Throws std::invalid_argument when the confidence vectors differ in length
/// or `out` has the wrong size. No allocation.
void similarity_features(SimilarityFeatureSet set, const SimilarityObject& x1, const SimilarityObject& x2,
                         std::span<double> out);

/// Convenience: the features in a new vector.
Eigen::VectorXd similarity_features(SimilarityFeatureSet set, const SimilarityObject& x1, const SimilarityObject& x2);

}  // namespace features
