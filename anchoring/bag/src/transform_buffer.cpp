#include "anchoring/bag/transform_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "anchoring/bag/conventions.hpp"

namespace anchoring::bag {

std::string TransformBuffer::add(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
                                 const RigidTransform& t, bool is_static) {
  if (parent.empty() || child.empty()) return "a transform without frame_id or child_frame_id";
  if (parent == child) return "a transform from frame '" + parent + "' to itself";
  if (!t.translation.allFinite() || !t.rotation.coeffs().allFinite()) {
    return "non-finite transform " + parent + " -> " + child;
  }
  const double norm = t.rotation.norm();
  if (std::abs(norm - 1.0) > 0.01) {
    return "rotation of " + parent + " -> " + child + " is not a unit quaternion (norm " + std::to_string(norm) + ")";
  }
  // Normalised unless already a unit quaternion to rounding (kept bit for bit then).
  RigidTransform n{t.translation, std::abs(norm - 1.0) < 1e-12 ? t.rotation : t.rotation.normalized()};
  auto [it, inserted] = links_.try_emplace(child);
  Link& link = it->second;
  if (inserted) {
    link.parent = parent;
    link.is_static = is_static;
  } else {
    if (link.parent != parent) {
      return "frame '" + child + "' has two parents, '" + link.parent + "' and '" + parent + "'";
    }
    if (link.is_static != is_static) {
      return "link " + parent + " -> " + child + " is given both on the static and on the moving topic";
    }
  }
  if (is_static) {
    link.samples.assign(1, Sample{stamp_ns, n});  // the latest static transform holds
    return {};
  }
  if (!link.samples.empty() && stamp_ns < link.samples.back().stamp_ns) link.sorted = false;
  if (!link.samples.empty() && stamp_ns == link.samples.back().stamp_ns) {
    link.samples.back().t = n;
  } else {
    link.samples.push_back(Sample{stamp_ns, n});
  }
  return {};
}

bool TransformBuffer::has_frame(const std::string& frame) const {
  if (links_.count(frame)) return true;
  return std::any_of(links_.begin(), links_.end(), [&](const auto& kv) { return kv.second.parent == frame; });
}

std::vector<std::string> TransformBuffer::chain(const std::string& frame) const {
  std::vector<std::string> out{frame};
  std::set<std::string> seen{frame};
  for (auto it = links_.find(frame); it != links_.end(); it = links_.find(it->second.parent)) {
    if (!seen.insert(it->second.parent).second) break;  // a cycle: stop at the repeat
    out.push_back(it->second.parent);
  }
  return out;
}

std::optional<RigidTransform> TransformBuffer::at(const std::string& child, const Link& link, std::int64_t stamp_ns,
                                                  std::int64_t tolerance_ns, std::string* problem) const {
  if (link.is_static) return link.samples.front().t;
  auto& samples = const_cast<Link&>(link).samples;
  if (!link.sorted) {
    std::stable_sort(samples.begin(), samples.end(),
                     [](const Sample& a, const Sample& b) { return a.stamp_ns < b.stamp_ns; });
    const_cast<Link&>(link).sorted = true;
  }
  const auto it = std::lower_bound(samples.begin(), samples.end(), stamp_ns,
                                   [](const Sample& s, std::int64_t t) { return s.stamp_ns < t; });
  if (it != samples.end() && it->stamp_ns == stamp_ns) return it->t;
  if (it == samples.begin() || it == samples.end()) {
    const Sample& nearest = it == samples.end() ? samples.back() : samples.front();
    if (std::llabs(nearest.stamp_ns - stamp_ns) <= tolerance_ns) return nearest.t;
    if (problem) {
      *problem = "link " + link.parent + " -> " + child + " is known only from " +
                 format_stamp(samples.front().stamp_ns) + " to " + format_stamp(samples.back().stamp_ns) + " s (" +
                 std::to_string(samples.size()) + " samples)";
    }
    return std::nullopt;
  }
  const Sample& a = *(it - 1);
  const Sample& b = *it;
  const double s = static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  return RigidTransform{(1.0 - s) * a.t.translation + s * b.t.translation, a.t.rotation.slerp(s, b.t.rotation)};
}

std::optional<RigidTransform> TransformBuffer::lookup(const std::string& target, const std::string& source,
                                                      std::int64_t stamp_ns, std::int64_t tolerance_ns,
                                                      std::string* problem) const {
  if (target == source) return RigidTransform{};
  for (const std::string* f : {&target, &source}) {
    if (!has_frame(*f)) {
      if (problem) *problem = "frame '" + *f + "' is in no transform";
      return std::nullopt;
    }
  }
  const auto up_source = chain(source);
  const auto up_target = chain(target);
  // The first frame of the source's chain that is on the target's chain.
  std::size_t i_common = up_source.size();
  std::size_t j_common = 0;
  for (std::size_t i = 0; i < up_source.size() && i_common == up_source.size(); ++i) {
    const auto j = std::find(up_target.begin(), up_target.end(), up_source[i]);
    if (j != up_target.end()) {
      i_common = i;
      j_common = static_cast<std::size_t>(j - up_target.begin());
    }
  }
  if (i_common == up_source.size()) {
    if (problem) {
      *problem = "frames '" + target + "' (root '" + up_target.back() + "') and '" + source + "' (root '" +
                 up_source.back() + "') are not connected";
    }
    return std::nullopt;
  }
  // source -> common, then common -> target (the inverse of target -> common).
  RigidTransform common_from_source;
  for (std::size_t i = 0; i < i_common; ++i) {
    const auto& link = links_.at(up_source[i]);
    const auto t = at(up_source[i], link, stamp_ns, tolerance_ns, problem);
    if (!t) return std::nullopt;
    common_from_source = *t * common_from_source;
  }
  RigidTransform common_from_target;
  for (std::size_t j = 0; j < j_common; ++j) {
    const auto& link = links_.at(up_target[j]);
    const auto t = at(up_target[j], link, stamp_ns, tolerance_ns, problem);
    if (!t) return std::nullopt;
    common_from_target = *t * common_from_target;
  }
  return common_from_target.inverse() * common_from_source;
}

}  // namespace anchoring::bag
