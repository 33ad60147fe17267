// Ray casting of a simulated scene into an organized depth cloud.
#include <cmath>
#include <limits>

#include "anchoring/simulator.hpp"
#include "simulator_geometry.hpp"

namespace anchoring {

DepthRender render_depth(const SimulatedScene& scene, const std::vector<bool>& active, const CameraIntrinsics& k,
                         const CameraPose& pose) {
  const int w = k.width, h = k.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  DepthRender r;
  r.cloud = features::OrganizedCloud(w, h);
  r.labels.assign(n, kPixelNothing);
  r.visible_pixels.assign(scene.objects.size(), 0);
  r.full_pixels.assign(scene.objects.size(), 0);
  std::vector<double> depth(n, std::numeric_limits<double>::infinity());
  const Eigen::Matrix3d rot = pose.orientation.toRotationMatrix();
  const Eigen::Vector3d o = pose.position;
  auto ray = [&](int u, int v) {  // map-frame direction whose camera z component is 1
    return Eigen::Vector3d(rot * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0));
  };
  const auto& table = scene.table;
  // Floor and table top: planes, depth = ray parameter since camera z is 1.
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d = ray(u, v);
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      if (d.z() >= 0.0) continue;
      if (o.z() > table.height) {
        const double t = (table.height - o.z()) / d.z();
        const Eigen::Vector3d p = o + t * d;
        if (detail::point_in_polygon(table.polygon, p.head<2>())) {
          depth[i] = t;
          r.labels[i] = kPixelTable;
          continue;
        }
      }
      depth[i] = -o.z() / d.z();
      r.labels[i] = kPixelFloor;
    }
  }
  // Objects: only the pixels inside each box's projected corners.
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    if (!active.empty() && !active[j]) continue;
    const auto& box = scene.objects[j].box;
    int u0 = 0, u1 = w - 1, v0 = 0, v1 = h - 1;
    bool all_in_front = true;
    double umin = 1e18, umax = -1e18, vmin = 1e18, vmax = -1e18;
    for (const auto& c : box.corners()) {
      const auto uv = project(k, pose.to_camera(c));
      if (!uv) {
        all_in_front = false;
        break;
      }
      umin = std::min(umin, uv->x());
      umax = std::max(umax, uv->x());
      vmin = std::min(vmin, uv->y());
      vmax = std::max(vmax, uv->y());
    }
    if (all_in_front) {
      if (umax < -0.5 || vmax < -0.5 || umin > w - 0.5 || vmin > h - 0.5) continue;
      u0 = std::max(0, static_cast<int>(std::floor(umin)));
      u1 = std::min(w - 1, static_cast<int>(std::ceil(umax)));
      v0 = std::max(0, static_cast<int>(std::floor(vmin)));
      v1 = std::min(h - 1, static_cast<int>(std::ceil(vmax)));
    }
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const double t = detail::ray_box(box, o, ray(u, v));
        if (!(t >= k.min_depth && t <= k.max_depth)) continue;
        ++r.full_pixels[j];
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
        if (t < depth[i]) {
          depth[i] = t;
          r.labels[i] = static_cast<int>(j);
        }
      }
    }
  }
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      const double t = depth[i];
      if (!(t >= k.min_depth && t <= k.max_depth)) {
        if (r.labels[i] < 0) r.labels[i] = kPixelNothing;
        continue;
      }
      if (r.labels[i] >= 0) ++r.visible_pixels[static_cast<std::size_t>(r.labels[i])];
      r.cloud.points[i] = Eigen::Vector3f(static_cast<float>((u - k.cx) / k.fx * t),
                                          static_cast<float>((v - k.cy) / k.fy * t), static_cast<float>(t));
    }
  }
  return r;
}

}  // namespace anchoring
