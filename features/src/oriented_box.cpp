#include "features/oriented_box.hpp"

#include <cmath>

namespace features {

std::array<Eigen::Vector3d, 8> OrientedBox::corners() const {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const double hx = 0.5 * size.x();
  const double hy = 0.5 * size.y();
  const double hz = 0.5 * size.z();
  constexpr double kSx[4] = {-1.0, 1.0, 1.0, -1.0};
  constexpr double kSy[4] = {-1.0, -1.0, 1.0, 1.0};
  std::array<Eigen::Vector3d, 8> out;
  for (int level = 0; level < 2; ++level) {
    const double z = center.z() + (level == 0 ? -hz : hz);
    for (int k = 0; k < 4; ++k) {
      const double lx = kSx[k] * hx;
      const double ly = kSy[k] * hy;
      out[static_cast<std::size_t>(4 * level + k)] =
          Eigen::Vector3d(center.x() + c * lx - s * ly, center.y() + s * lx + c * ly, z);
    }
  }
  return out;
}

bool OrientedBox::contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - center;
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const double lx = c * d.x() + s * d.y();
  const double ly = -s * d.x() + c * d.y();
  return std::abs(lx) <= 0.5 * size.x() && std::abs(ly) <= 0.5 * size.y() &&
         std::abs(d.z()) <= 0.5 * size.z();
}

}  // namespace features
