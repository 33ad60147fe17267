#include "anchoring/data_association.hpp"

#include <cmath>
#include <limits>

#include "anchoring/assignment.hpp"
#include "pgm/inference.hpp"

namespace anchoring {

std::string to_string(AssociationMethod m) {
  return m == AssociationMethod::kHungarian ? "hungarian" : "nearest-neighbour";
}

AssociationMethod parse_association_method(std::string_view name) {
  if (name == "hungarian") return AssociationMethod::kHungarian;
  if (name == "nearest-neighbour") return AssociationMethod::kNearestNeighbour;
  throw pgm::OptionsError("association method: expected \"hungarian\" or \"nearest-neighbour\", found \"" +
                          std::string(name) + "\"");
}

void AssociationOptions::validate() const {
  if (!std::isfinite(threshold)) {
    throw pgm::OptionsError("AssociationOptions.threshold must be finite");
  }
}

AssociationResult associate(const Eigen::MatrixXd& similarity, const AssociationOptions& options) {
  options.validate();
  const auto n = static_cast<std::size_t>(similarity.rows());
  const int m = static_cast<int>(similarity.cols());
  AssociationResult result;
  result.anchor_of_object.assign(n, -1);
  result.proposed_anchor_of_object.assign(n, -1);
  result.similarity_of_object.assign(n, std::numeric_limits<double>::quiet_NaN());

  if (options.method == AssociationMethod::kHungarian) {
    const AssignmentResult assignment = solve_assignment(similarity);
    result.proposed_anchor_of_object = assignment.column_of_row;
  } else {
    // Checks finiteness the same way the Hungarian path does.
    for (Eigen::Index r = 0; r < similarity.rows(); ++r) {
      for (Eigen::Index c = 0; c < similarity.cols(); ++c) {
        if (!std::isfinite(similarity(r, c))) {
          throw AssignmentError("association: similarity(" + std::to_string(r) + ", " +
                                std::to_string(c) + ") is not finite");
        }
      }
    }
    std::vector<char> taken(static_cast<std::size_t>(m), 0);
    for (std::size_t i = 0; i < n; ++i) {
      int best = -1;
      for (int j = 0; j < m; ++j) {
        if (taken[static_cast<std::size_t>(j)]) continue;
        if (best < 0 || similarity(static_cast<Eigen::Index>(i), j) <
                            similarity(static_cast<Eigen::Index>(i), best)) {
          best = j;
        }
      }
      result.proposed_anchor_of_object[i] = best;
      // A rejected proposal leaves the anchor free for later objects.
      if (best >= 0 && similarity(static_cast<Eigen::Index>(i), best) < options.threshold) {
        taken[static_cast<std::size_t>(best)] = 1;
      }
    }
  }

  for (std::size_t i = 0; i < n; ++i) {
    const int j = result.proposed_anchor_of_object[i];
    if (j < 0) continue;
    const double s = similarity(static_cast<Eigen::Index>(i), j);
    result.similarity_of_object[i] = s;
    if (s < options.threshold) result.anchor_of_object[i] = j;
  }
  return result;
}

std::vector<int> gate_anchors(const std::vector<Eigen::Vector3d>& object_positions,
                              const std::vector<Eigen::Vector3d>& anchor_positions, double radius) {
  std::vector<int> out;
  const double r2 = radius * radius;
  for (std::size_t j = 0; j < anchor_positions.size(); ++j) {
    bool near = std::isinf(radius) && radius > 0;
    for (std::size_t i = 0; !near && i < object_positions.size(); ++i) {
      near = (object_positions[i] - anchor_positions[j]).squaredNorm() <= r2;
    }
    if (near) out.push_back(static_cast<int>(j));
  }
  return out;
}

void OffsetOptions::validate() const {
  if (!(max_offset >= 0.0) || !std::isfinite(max_offset)) {
    throw pgm::OptionsError("OffsetOptions.max_offset must be finite and >= 0 (metres)");
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    throw pgm::OptionsError("OffsetOptions.tolerance must be finite and > 0 (metres)");
  }
  if (min_support < 1) throw pgm::OptionsError("OffsetOptions.min_support must be >= 1");
}

std::optional<OffsetEstimate> estimate_common_offset(const std::vector<Eigen::Vector3d>& objects,
                                                     const std::vector<int>& object_classes,
                                                     const std::vector<Eigen::Vector3d>& anchors,
                                                     const std::vector<int>& anchor_classes,
                                                     const OffsetOptions& options) {
  const std::size_t n = objects.size();
  const std::size_t m = anchors.size();
  if (n < static_cast<std::size_t>(options.min_support) || m == 0) return std::nullopt;
  // Candidate offsets: anchor - object of every compatible pair in range.
  struct Pair {
    std::size_t object;
    Eigen::Vector2d offset;
  };
  std::vector<Pair> pairs;
  const double r2 = options.max_offset * options.max_offset;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      const int ci = object_classes[i];
      const int cj = anchor_classes[j];
      if (ci >= 0 && cj >= 0 && ci != cj) continue;
      const Eigen::Vector2d d = (anchors[j] - objects[i]).head<2>();
      if (d.squaredNorm() <= r2) pairs.push_back({i, d});
    }
  }
  const double t2 = options.tolerance * options.tolerance;
  std::vector<int> last_vote(n, -1);
  // Objects with a pair within the tolerance of `t`.
  auto support = [&](const Eigen::Vector2d& t, int vote) {
    int count = 0;
    for (const Pair& p : pairs) {
      if (last_vote[p.object] == vote || (p.offset - t).squaredNorm() > t2) continue;
      last_vote[p.object] = vote;
      ++count;
    }
    return count;
  };
  int vote = 0;
  const int without = support(Eigen::Vector2d::Zero(), vote++);
  int best = -1;
  std::size_t best_pair = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int s = support(pairs[k].offset, vote++);
    if (s > best) {
      best = s;
      best_pair = k;
    }
  }
  if (best < options.min_support || best <= without) return std::nullopt;
  // Refine: the mean of each supporter's closest pair to the winning offset.
  const Eigen::Vector2d t0 = pairs[best_pair].offset;
  std::vector<double> closest(n, std::numeric_limits<double>::infinity());
  std::vector<Eigen::Vector2d> chosen(n, Eigen::Vector2d::Zero());
  for (const Pair& p : pairs) {
    const double d2 = (p.offset - t0).squaredNorm();
    if (d2 <= t2 && d2 < closest[p.object]) {
      closest[p.object] = d2;
      chosen[p.object] = p.offset;
    }
  }
  OffsetEstimate e;
  int used = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(closest[i])) {
      e.offset += chosen[i];
      ++used;
    }
  }
  e.offset /= used;
  e.support = best;
  e.support_without = without;
  return e;
}

}  // namespace anchoring
