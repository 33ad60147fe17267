// Algorithm 2 per anchor on a 640 x 480 organized cloud. Target (issue):
// under 0.5 ms per anchor. The argument is the box side in millimetres at
// 1.5 m from the camera (the pixel window grows with its square).
#include <cmath>

#include <benchmark/benchmark.h>

#include "anchoring/removed_object_detector.hpp"

namespace {

using namespace anchoring;

// Camera at the origin looking along map +x; every pixel sees a wall 1.6 m
// ahead, so every window pixel holds a valid point to test against the hull.
void BM_RemovedObjectCheck(benchmark::State& state) {
  const double side = static_cast<double>(state.range(0)) / 1000.0;
  CameraIntrinsics k;  // 640 x 480, f = 525
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  CameraPose pose;
  pose.orientation = Eigen::Quaterniond(r);
  features::OrganizedCloud cloud(k.width, k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      cloud.at(u, v) = Eigen::Vector3f(static_cast<float>((u - k.cx) / k.fx * 1.6),
                                       static_cast<float>((v - k.cy) / k.fy * 1.6), 1.6f);
  features::OrientedBox box;
  box.center = {1.5, 0.0, 0.0};
  box.size = {side, side, side};
  box.yaw = 0.4;
  const RemovedObjectDetector detector;
  int window = 0;
  for (auto _ : state) {
    const RemovalResult res = detector.check(box, pose, k, cloud);
    window = (res.u_max - res.u_min + 1) * (res.v_max - res.v_min + 1);
    benchmark::DoNotOptimize(res.points_inside);
  }
  state.counters["window_pixels"] = window;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RemovedObjectCheck)->Arg(20)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond);

}  // namespace
