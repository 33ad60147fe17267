#include "anchoring/removed_object_detector.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "pgm/inference.hpp"

namespace anchoring {
namespace {

using features::OrganizedCloud;
using features::OrientedBox;

// A camera 1.2 m above the floor at the map origin, looking along +x and
// 20 degrees down, over a table whose top is at z = 0.75.
struct Scene {
  CameraIntrinsics k;
  CameraPose pose;
  double table_height = 0.75;
  std::vector<OrientedBox> boxes;  // solid objects
  std::optional<double> wall_x;    // a vertical wall x = wall_x

  Scene() {
    k.width = 320;
    k.height = 240;
    k.fx = k.fy = 262.5;
    k.cx = 159.5;
    k.cy = 119.5;
    const double pitch = 20.0 * M_PI / 180.0;
    const Eigen::Vector3d forward(std::cos(pitch), 0.0, -std::sin(pitch));
    const Eigen::Vector3d right(0.0, -1.0, 0.0);
    const Eigen::Vector3d down = forward.cross(right);
    Eigen::Matrix3d r;
    r << right, down, forward;
    pose.orientation = Eigen::Quaterniond(r);
    pose.position = Eigen::Vector3d(0.0, 0.0, 1.2);
  }

  // Ray cast of every pixel: the nearest hit among the table top
  // (x in [0.4, 2.5], |y| <= 1), the boxes and the wall.
  OrganizedCloud render() const {
    OrganizedCloud cloud(k.width, k.height);
    const Eigen::Matrix3d r = pose.orientation.toRotationMatrix();
    for (int v = 0; v < k.height; ++v) {
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3d dc((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const Eigen::Vector3d d = r * dc;
        const Eigen::Vector3d& o = pose.position;
        double best = std::numeric_limits<double>::infinity();
        if (d.z() < 0) {
          const double t = (table_height - o.z()) / d.z();
          const Eigen::Vector3d h = o + t * d;
          if (h.x() >= 0.4 && h.x() <= 2.5 && std::abs(h.y()) <= 1.0) best = std::min(best, t);
        }
        if (wall_x && d.x() > 0) best = std::min(best, (*wall_x - o.x()) / d.x());
        for (const auto& b : boxes) {
          const double c = std::cos(b.yaw), s = std::sin(b.yaw);
          const Eigen::Vector3d ol(c * (o.x() - b.center.x()) + s * (o.y() - b.center.y()),
                                   -s * (o.x() - b.center.x()) + c * (o.y() - b.center.y()), o.z() - b.center.z());
          const Eigen::Vector3d dl(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
          double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
          for (int a = 0; a < 3; ++a) {
            const double lo = (-0.5 * b.size[a] - ol[a]) / dl[a];
            const double hi = (0.5 * b.size[a] - ol[a]) / dl[a];
            t0 = std::max(t0, std::min(lo, hi));
            t1 = std::min(t1, std::max(lo, hi));
          }
          if (t0 <= t1) best = std::min(best, t0);
        }
        if (std::isfinite(best)) cloud.at(u, v) = (dc * best).cast<float>();
      }
    }
    return cloud;
  }
};

OrientedBox box_on_table(double x, double y, double dx, double dy, double dz, double yaw = 0.0) {
  OrientedBox b;
  b.center = Eigen::Vector3d(x, y, 0.75 + 0.5 * dz);
  b.size = Eigen::Vector3d(dx, dy, dz);
  b.yaw = yaw;
  return b;
}

TEST(RemovedObjectDetector, EmptyPlaceOnTheTableMeansRemoved) {
  Scene scene;
  const OrientedBox anchor_box = box_on_table(1.5, 0.1, 0.1, 0.08, 0.1, 0.3);
  const RemovalResult r = RemovedObjectDetector().check(anchor_box, scene.pose, scene.k, scene.render());
  EXPECT_EQ(r.outcome, RemovalCheck::kRemoved);
  EXPECT_EQ(r.points_inside, 0);
  EXPECT_LE(r.u_min, r.u_max);
}

TEST(RemovedObjectDetector, ObjectStillThereIsPresent) {
  Scene scene;
  const OrientedBox anchor_box = box_on_table(1.5, 0.1, 0.1, 0.08, 0.1, 0.3);
  scene.boxes.push_back(anchor_box);
  const RemovalResult r = RemovedObjectDetector().check(anchor_box, scene.pose, scene.k, scene.render());
  EXPECT_EQ(r.outcome, RemovalCheck::kPresentOrOccluded);
  EXPECT_GT(r.points_inside, 100);
}

TEST(RemovedObjectDetector, SmallObjectSlightlyMovedStillCountsAsPresent) {
  Scene scene;
  const OrientedBox anchor_box = box_on_table(1.5, 0.0, 0.18, 0.03, 0.02);
  OrientedBox moved = anchor_box;
  moved.center.x() += 0.01;
  scene.boxes.push_back(moved);
  const RemovalResult r = RemovedObjectDetector().check(anchor_box, scene.pose, scene.k, scene.render());
  EXPECT_EQ(r.outcome, RemovalCheck::kPresentOrOccluded);
}

TEST(RemovedObjectDetector, OccludedObjectIsNotRemoved) {
  Scene scene;
  const OrientedBox anchor_box = box_on_table(1.6, 0.0, 0.1, 0.1, 0.1);
  // A tall box between the camera and the anchor hides it completely.
  scene.boxes.push_back(box_on_table(1.0, 0.0, 0.1, 0.3, 0.45));
  const OrganizedCloud cloud = scene.render();
  const RemovalResult r = RemovedObjectDetector().check(anchor_box, scene.pose, scene.k, cloud);
  EXPECT_EQ(r.outcome, RemovalCheck::kPresentOrOccluded);
  EXPECT_GT(r.points_inside, 100);
}

TEST(RemovedObjectDetector, PointsBehindTheBoxAreNoEvidence) {
  Scene scene;
  scene.wall_x = 1.7;
  const OrientedBox anchor_box = box_on_table(1.5, 0.0, 0.1, 0.1, 0.2);
  const RemovalResult r = RemovedObjectDetector().check(anchor_box, scene.pose, scene.k, scene.render());
  EXPECT_EQ(r.outcome, RemovalCheck::kRemoved);
}

TEST(RemovedObjectDetector, BoxNotFullyInViewCannotBeJudged) {
  Scene scene;
  const OrganizedCloud cloud = scene.render();
  const RemovedObjectDetector detector;
  // Far to the side: outside the image.
  EXPECT_EQ(detector.check(box_on_table(1.5, 2.0, 0.1, 0.1, 0.1), scene.pose, scene.k, cloud).outcome,
            RemovalCheck::kNotFullyInView);
  // Straddling the left image border (u = 0 is at y ~ tan(31.4 deg) * depth).
  const double depth = 1.5;
  const double y_edge = depth * scene.k.cx / scene.k.fx;
  EXPECT_EQ(detector.check(box_on_table(1.5, y_edge, 0.1, 0.2, 0.1), scene.pose, scene.k, cloud).outcome,
            RemovalCheck::kNotFullyInView);
  // Beyond the maximum depth.
  EXPECT_EQ(detector.check(box_on_table(6.0, 0.0, 0.1, 0.1, 0.1), scene.pose, scene.k, cloud).outcome,
            RemovalCheck::kNotFullyInView);
  // Behind the camera.
  EXPECT_EQ(detector.check(box_on_table(-1.0, 0.0, 0.1, 0.1, 0.1), scene.pose, scene.k, cloud).outcome,
            RemovalCheck::kNotFullyInView);
}

TEST(RemovedObjectDetector, ThresholdDecidesBetweenFewPointsAndEnough) {
  Scene scene;
  const OrientedBox anchor_box = box_on_table(1.5, 0.0, 0.1, 0.1, 0.1);
  scene.boxes.push_back(anchor_box);
  const OrganizedCloud cloud = scene.render();
  const int n = RemovedObjectDetector().check(anchor_box, scene.pose, scene.k, cloud).points_inside;
  ASSERT_GT(n, 1);
  // No cap from the projected area here: n alone decides.
  EXPECT_EQ(RemovedObjectDetector({.min_points = n, .min_fraction = 1e9})
                .check(anchor_box, scene.pose, scene.k, cloud)
                .outcome,
            RemovalCheck::kPresentOrOccluded);
  EXPECT_EQ(RemovedObjectDetector({.min_points = n + 1, .min_fraction = 1e9})
                .check(anchor_box, scene.pose, scene.k, cloud)
                .outcome,
            RemovalCheck::kRemoved);
}

// The projected area is the box's silhouette: count the pixels whose ray
// hits the box when nothing else is in the scene.
TEST(RemovedObjectDetector, ProjectedAreaMatchesTheRenderedSilhouette) {
  Scene scene;
  const OrientedBox anchor_box = box_on_table(1.4, 0.15, 0.2, 0.12, 0.15, 0.5);
  scene.boxes.push_back(anchor_box);
  scene.table_height = -10.0;  // no table in view
  const OrganizedCloud cloud = scene.render();
  int silhouette = 0;
  for (const auto& p : cloud.points) silhouette += OrganizedCloud::is_valid(p) ? 1 : 0;
  ASSERT_GT(silhouette, 200);
  const RemovalResult r = RemovedObjectDetector().check(anchor_box, scene.pose, scene.k, cloud);
  // Pixel centres against a continuous polygon: the difference is about half
  // the perimeter in pixels at most.
  EXPECT_NEAR(r.projected_area, silhouette, 0.1 * silhouette);
  EXPECT_EQ(r.threshold, 20);  // a large box: n itself
}

// A knife far away in a low-resolution image covers too few pixels for a
// fixed n = 20; the threshold follows its projected area instead.
TEST(RemovedObjectDetector, ThinObjectFarAwayInALowResolutionCloudIsPresent) {
  Scene scene;
  scene.k.width = 160;
  scene.k.height = 120;
  scene.k.fx = scene.k.fy = 131.25;
  scene.k.cx = 79.5;
  scene.k.cy = 59.5;
  const OrientedBox knife = box_on_table(2.2, 0.1, 0.22, 0.02, 0.012, 0.4);
  scene.boxes.push_back(knife);
  const OrganizedCloud there = scene.render();
  const RemovalResult present = RemovedObjectDetector().check(knife, scene.pose, scene.k, there);
  EXPECT_EQ(present.outcome, RemovalCheck::kPresentOrOccluded);
  EXPECT_LT(present.points_inside, 20);
  EXPECT_LT(present.threshold, 20);
  EXPECT_GE(present.threshold, 1);
  EXPECT_EQ(
      RemovedObjectDetector({.min_points = 20, .min_fraction = 1e9}).check(knife, scene.pose, scene.k, there).outcome,
      RemovalCheck::kRemoved);
  scene.boxes.clear();
  EXPECT_EQ(RemovedObjectDetector().check(knife, scene.pose, scene.k, scene.render()).outcome, RemovalCheck::kRemoved);
}

// A last box that reached into the table (heights are measured with noise)
// contains table points once its object is gone, unless the supporting
// surface is known and cut off.
TEST(RemovedObjectDetector, SupportSurfaceUnderTheBoxIsNoEvidence) {
  Scene scene;
  OrientedBox sunk = box_on_table(1.5, 0.0, 0.12, 0.12, 0.03);
  sunk.center.z() -= 0.02;  // bottom 2 cm below the table top
  const OrganizedCloud cloud = scene.render();
  const RemovedObjectDetector detector;
  const RemovalResult without = detector.check(sunk, scene.pose, scene.k, cloud);
  EXPECT_EQ(without.outcome, RemovalCheck::kPresentOrOccluded);
  const RemovalResult with = detector.check(sunk, scene.pose, scene.k, cloud, scene.table_height);
  EXPECT_EQ(with.outcome, RemovalCheck::kRemoved);
  EXPECT_EQ(with.points_inside, 0);
  // The object still there is still found with the cut box.
  scene.boxes.push_back(box_on_table(1.5, 0.0, 0.12, 0.12, 0.03));
  EXPECT_EQ(detector.check(sunk, scene.pose, scene.k, scene.render(), scene.table_height).outcome,
            RemovalCheck::kPresentOrOccluded);
}

TEST(RemovedObjectDetector, RejectsANonPositiveFraction) {
  EXPECT_THROW(RemovedObjectDetector({.min_points = 20, .min_fraction = 0.0}), pgm::OptionsError);
}

TEST(RemovedObjectDetector, RejectsACloudOfTheWrongSize) {
  Scene scene;
  EXPECT_THROW(
      RemovedObjectDetector().check(box_on_table(1.5, 0, 0.1, 0.1, 0.1), scene.pose, scene.k, OrganizedCloud(10, 10)),
      std::invalid_argument);
}

TEST(ConvexHull, BoxAndApexGiveNinePlanes) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  pts.emplace_back(0.5, 0.5, 3.0);
  const ConvexHull h = convex_hull_planes(pts);
  EXPECT_EQ(h.normals.size(), 9u);
  EXPECT_TRUE(h.contains({0.5, 0.5, 2.0}));
  EXPECT_TRUE(h.contains({0.5, 0.5, 0.5}));
  EXPECT_FALSE(h.contains({0.9, 0.9, 2.0}));
  EXPECT_FALSE(h.contains({0.5, 0.5, -0.01}));
  for (const auto& p : pts) EXPECT_TRUE(h.contains(p, -1e-9));
}

// Membership against an independent test: p is in the hull of a box and an
// apex q iff p is in the box or on a segment from q to a box point, i.e. the
// ray from q through p leaves the box at or beyond p.
TEST(ConvexHull, MembershipMatchesTheRayTestForRandomPoints) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> coord(-1.0, 4.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const Eigen::Vector3d q(2.3, -1.1, 3.2);
  pts.push_back(q);
  const ConvexHull h = convex_hull_planes(pts);
  EXPECT_LE(h.normals.size(), 9u);
  int inside = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
    // Segment q + t (p - q), t >= 1 beyond p, intersects the unit box?
    const Eigen::Vector3d d = p - q;
    double t0 = 1.0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      const double lo = (0.0 - q[a]) / d[a], hi = (1.0 - q[a]) / d[a];
      t0 = std::max(t0, std::min(lo, hi));
      t1 = std::min(t1, std::max(lo, hi));
    }
    const bool expected = t0 <= t1;
    if (std::abs(t1 - t0) < 1e-6) continue;  // grazing: skip
    EXPECT_EQ(h.contains(p), expected) << p.transpose();
    inside += expected;
  }
  EXPECT_GT(inside, 50);
}

}  // namespace
}  // namespace anchoring
