#pragma once
// Removed-object detection (Section 4.2.3, Algorithm 2): an untracked anchor's
// object was physically removed when its whole last box lies in the camera
// frustum and (almost) no measured point lies inside the convex hull of the
// box corners and the camera origin, i.e. nothing is seen where the object
// should be nor in front of it.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anchoring/camera.hpp"
#include "features/organized_cloud.hpp"
#include "features/oriented_box.hpp"

namespace anchoring {

enum class RemovalCheck {
  kNotFullyInView,     // some corner outside the depth range or the image: cannot tell
  kPresentOrOccluded,  // at least the threshold's number of points inside the hull
  kRemoved,            // fully in view and fewer points inside the hull than the threshold
};

std::string to_string(RemovalCheck c);

struct RemovedObjectOptions {
  /// Algorithm 2's n: with fewer points than this inside the hull the object
  /// is considered removed. The paper gives no value; 20 points is far below
  /// what a mug at 3 m leaves in a 640 x 480 cloud and far above isolated
  /// noise. Capped by `min_fraction` for boxes that cover few pixels.
  int min_points = 20;
  /// The threshold actually used is min(min_points, ceil(min_fraction * A)),
  /// at least 1, where A is the area in pixels of the box's projection (the
  /// convex hull of its projected corners). A knife seen from 1.5 m covers a
  /// few dozen pixels of a 640 x 480 image and fewer than ten of a 160 x 120
  /// one: a fixed n would call it removed while it lies in plain view. A
  /// large value leaves n alone.
  double min_fraction = 0.25;
  /// A point counts as inside only when it lies at least this far (metres)
  /// inside every face of the box itself (not the faces through the camera
  /// origin). Keeps the table surface under the box (which lies on the box's
  /// bottom face, up to sensor noise) from counting as evidence, without
  /// shaving the silhouette of thin objects. 0 is Algorithm 2 literally.
  double inside_margin = 0.005;
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

/// The planes of a convex polyhedron in Hesse normal form, normals pointing
/// out: a point p is inside when normal . p <= offset for every plane.
struct ConvexHull {
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> offsets;
  /// True when p lies at least `margin` inside every face.
  bool contains(const Eigen::Vector3d& p, double margin = 0.0) const;
};

/// Convex hull of a small point set (at least four points not all coplanar)
/// as plane inequalities; coplanar faces are merged, so the hull of a box and
/// an outside point has at most 9 planes (Fig. 7).
ConvexHull convex_hull_planes(const std::vector<Eigen::Vector3d>& points);

struct RemovalResult {
  RemovalCheck outcome = RemovalCheck::kNotFullyInView;
  /// Points found inside the hull (0 when not fully in view).
  int points_inside = 0;
  /// The point threshold applied (see RemovedObjectOptions::min_fraction) and
  /// the projected box area in pixels it came from; 0 when not fully in view.
  int threshold = 0;
  double projected_area = 0.0;
  /// The pixel window searched (inclusive), empty when not fully in view.
  int u_min = 0, u_max = -1, v_min = 0, v_max = -1;
};

class RemovedObjectDetector {
 public:
  explicit RemovedObjectDetector(RemovedObjectOptions options = {});
  const RemovedObjectOptions& options() const { return options_; }

  /// Algorithm 2 for the box `box` (map frame), seen by a camera with
  /// intrinsics `camera` at `pose`, against the organized, projectable cloud
  /// `cloud` (camera frame; its size must equal the intrinsics' image size,
  /// otherwise std::invalid_argument). `support_height`: the z (map frame) of
  /// the surface the object stands on, when known; the part of the box below
  /// it is cut off, so that the surface itself, seen where the object stood,
  /// is no evidence even when the last box reached into it (box heights are
  /// measured with noise).
  RemovalResult check(const features::OrientedBox& box, const CameraPose& pose, const CameraIntrinsics& camera,
                      const features::OrganizedCloud& cloud, std::optional<double> support_height = std::nullopt) const;

 private:
  RemovedObjectOptions options_;
};

}  // namespace anchoring
