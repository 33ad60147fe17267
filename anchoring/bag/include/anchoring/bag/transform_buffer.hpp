#pragma once
// The transforms of a bag's /tf and /tf_static topics: a tree of frames, each
// with its parent and either one static transform or samples over time. A
// lookup composes the chain between two frames, interpolating every moving
// link at the stamp (linear in translation, slerp in rotation).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace anchoring::bag {

/// A rigid transform: p_parent = rotation * p_child + translation.
struct RigidTransform {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  RigidTransform operator*(const RigidTransform& b) const {
    return RigidTransform{rotation * b.translation + translation, rotation * b.rotation};
  }
  RigidTransform inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return RigidTransform{-(inv * translation), inv};
  }
};

class TransformBuffer {
 public:
  /// Adds parent -> child at `stamp_ns` (static: valid at all times). Returns
  /// the problem (empty when fine): a frame with a second parent, a
  /// non-finite value, a rotation that is not a unit quaternion (within 1 %,
  /// normalised), a static link also given as moving.
  std::string add(const std::string& parent, const std::string& child, std::int64_t stamp_ns, const RigidTransform& t,
                  bool is_static);

  /// The transform that maps points of `source` into `target` at the stamp;
  /// on failure empty, with `problem` saying why (frames unknown or not
  /// connected, the stamp outside a moving link's samples by more than
  /// `tolerance_ns`).
  std::optional<RigidTransform> lookup(const std::string& target, const std::string& source, std::int64_t stamp_ns,
                                       std::int64_t tolerance_ns, std::string* problem = nullptr) const;

  bool empty() const { return links_.empty(); }
  bool has_frame(const std::string& frame) const;

 private:
  struct Sample {
    std::int64_t stamp_ns;
    RigidTransform t;
  };
  struct Link {
    std::string parent;
    bool is_static = false;
    std::vector<Sample> samples;  // sorted by stamp once finished
    bool sorted = true;
  };
  std::optional<RigidTransform> at(const std::string& child, const Link& link, std::int64_t stamp_ns,
                                   std::int64_t tolerance_ns, std::string* problem) const;
  // Chain from `frame` to its root: the frames passed, frame first.
  std::vector<std::string> chain(const std::string& frame) const;

  mutable std::map<std::string, Link> links_;  // by child frame
};

}  // namespace anchoring::bag
