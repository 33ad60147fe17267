#pragma once
// Object-anchor data association (Section 4.2.2): Algorithm 1 (an optimal
// assignment of new objects to nearby untracked anchors by the Hungarian
// method, then a threshold on the similarity) and the greedy nearest-
// neighbour baseline of Fig. 6.

#include <optional>
#include <span>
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

/// One object-anchor pair inside the gating region, with s(x, a).
struct GatedPair {
  int object = 0;
  int anchor = 0;
  double similarity = 0.0;
};

/// Algorithm 1 on the gated pairs alone: `objects` new objects, `anchors`
/// candidate anchors, and s(x, a) of each pair within the gating region; a
/// pair that is not listed (outside the gate) is never proposed.
///
/// The assignment gives every pair the cost min(s, threshold), and a missing
/// pair the threshold: the cost of leaving an object to Discover. It thus
/// chooses the accepted pairs that maximise the summed margin
/// (threshold - s), the gated global-nearest-neighbour rule of multi-target
/// tracking. Pairs at or above the threshold cost the same as no pair, so
/// the problem splits exactly into the connected components of the
/// bipartite graph of the pairs below the threshold, and the Hungarian
/// method runs on each component by itself (the cost grows with the
/// components, not with objects x anchors). An object left to Discover
/// reports as its proposal its most similar gated anchor that no accepted
/// pair took (at or above the threshold, by the optimality of the
/// assignment), or none (-1, NaN).
///
/// The nearest-neighbour method takes, for each object in turn, its most
/// similar free gated anchor. Throws AssignmentError on a non-finite
/// similarity and std::invalid_argument on an index out of range or a
/// repeated pair.
AssociationResult associate_gated(int objects, int anchors, std::span<const GatedPair> pairs,
                                  const AssociationOptions& options = {});

/// The same problem as one assignment over the whole objects x anchors
/// matrix, without the split into components: the reference that
/// associate_gated is tested against (same accepted pairs up to ties).
AssociationResult associate_gated_dense(int objects, int anchors, std::span<const GatedPair> pairs,
                                        const AssociationOptions& options = {});

/// The gating region: indices of the candidate anchors (positions in
/// `anchor_positions`) that lie within `radius` metres of at least one object
/// position. A radius of +infinity keeps every anchor.
std::vector<int> gate_anchors(const std::vector<Eigen::Vector3d>& object_positions,
                              const std::vector<Eigen::Vector3d>& anchor_positions, double radius);

/// Localisation drift between observation stops: when the robot's pose
/// estimate is off by a few centimetres at a new stop, every object it sees
/// there lands shifted by the same planar offset, which can exceed the
/// spacing of cutlery. OffsetOptions tune its estimate from the new objects
/// of a frame and the candidate anchors (estimate_common_offset).
struct OffsetOptions {
  /// Estimate and apply the offset.
  bool enabled = true;
  /// Largest offset considered (metres, horizontal).
  double max_offset = 0.35;
  /// Pairs within this distance (metres) of an offset support it.
  double tolerance = 0.03;
  /// Fewest new objects that must support an offset before it is used; an
  /// offset must also be supported by more objects than no offset at all.
  int min_support = 3;
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

struct OffsetEstimate {
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // add to an object's position to reach the anchors' map
  int support = 0;                                   // objects that agree with it
  int support_without = 0;                           // objects that agree with no offset
};

/// The common horizontal offset t that brings the most objects onto an
/// anchor of the same class (object + t within `tolerance` of the anchor),
/// found by voting over every object-anchor pair of the same class closer
/// than `max_offset`, then averaged over its supporters. `object_classes` and
/// `anchor_classes` are class indices (-1 matches any). Empty when fewer than
/// `min_support` objects support the best offset or when no offset does
/// better than none.
std::optional<OffsetEstimate> estimate_common_offset(const std::vector<Eigen::Vector3d>& objects,
                                                     const std::vector<int>& object_classes,
                                                     const std::vector<Eigen::Vector3d>& anchors,
                                                     const std::vector<int>& anchor_classes,
                                                     const OffsetOptions& options);

}  // namespace anchoring
