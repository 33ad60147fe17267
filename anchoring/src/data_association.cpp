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

}  // namespace anchoring
