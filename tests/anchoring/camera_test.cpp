#include "anchoring/camera.hpp"

#include <gtest/gtest.h>

namespace anchoring {
namespace {

TEST(Camera, ProjectsThePrincipalPointAndRejectsPointsBehind) {
  CameraIntrinsics k;
  const auto c = project(k, {0.0, 0.0, 2.0});
  ASSERT_TRUE(c);
  EXPECT_DOUBLE_EQ(c->x(), k.cx);
  EXPECT_DOUBLE_EQ(c->y(), k.cy);
  // 0.5 m right at 2 m depth: 525 * 0.25 pixels right of the centre.
  EXPECT_DOUBLE_EQ(project(k, {0.5, 0.0, 2.0})->x(), k.cx + 131.25);
  EXPECT_FALSE(project(k, {0.0, 0.0, -1.0}));
  EXPECT_TRUE(in_frustum(k, {0.0, 0.0, 2.0}));
  EXPECT_FALSE(in_frustum(k, {0.0, 0.0, 0.1}));  // closer than min_depth
  EXPECT_FALSE(in_frustum(k, {0.0, 0.0, 5.0}));  // beyond max_depth
  EXPECT_FALSE(in_frustum(k, {3.0, 0.0, 2.0}));  // right of the image
}

TEST(Camera, PoseMapsCameraPointsToTheMapAndBack) {
  CameraPose pose;
  pose.position = {1.0, 2.0, 3.0};
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d p(0.1, -0.2, 1.5);
  EXPECT_TRUE(pose.to_camera(pose.to_map(p)).isApprox(p, 1e-12));
}

}  // namespace
}  // namespace anchoring
