#pragma once
// Object-anchor data association (Section 4.2.2): Algorithm 1 (an optimal
// assignment of new objects to nearby untracked anchors by the Hungarian
// method, then a threshold on the similarity) and the greedy nearest-
// neighbour baseline of Fig. 6.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace anchoring {

enum class AssociationMethod {
  kHungarian,         // Algorithm 1: jointly optimal assignment (global nearest neighbour)
  kNearestNeighbour,  // Fig. 6: each object in turn takes its most similar free anchor
};

std::string to_string(AssociationMethod m);
/// Parses "hungarian" / "nearest-neighbour"; throws pgm::OptionsError otherwise.
AssociationMethod parse_association_method(std::string_view name);

struct AssociationOptions {
  AssociationMethod method = AssociationMethod::kHungarian;
  /// An assigned pair is accepted (Reacquire) only when s(x, a) < threshold;
  /// 0 is the SVM's decision boundary (Algorithm 1, line 7).
  double threshold = 0.0;
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

struct AssociationResult {
  /// For each object: the anchor it is associated to (Reacquire), or -1 when
  /// a new anchor must be created (Discover). Anchors are column indices of
  /// the similarity matrix.
  std::vector<int> anchor_of_object;
  /// For each object: the anchor the assignment proposed before the threshold
  /// was applied (-1 when no anchor was left for it) and its similarity
  /// (NaN when none).
  std::vector<int> proposed_anchor_of_object;
  std::vector<double> similarity_of_object;
};

/// `similarity(i, j)` = s(x_i, a_j), the signed distance of the similarity SVM
/// (< 0: same object). Rows are new objects, columns nearby untracked anchors;
/// either may be empty. Throws AssignmentError on non-finite entries.
AssociationResult associate(const Eigen::MatrixXd& similarity, const AssociationOptions& options = {});

/// The gating region: indices of the candidate anchors (positions in
/// `anchor_positions`) that lie within `radius` metres of at least one object
/// position. A radius of +infinity keeps every anchor.
std::vector<int> gate_anchors(const std::vector<Eigen::Vector3d>& object_positions,
                              const std::vector<Eigen::Vector3d>& anchor_positions, double radius);

}  // namespace anchoring
