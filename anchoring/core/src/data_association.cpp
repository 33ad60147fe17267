#include "anchoring/data_association.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "anchoring/assignment.hpp"
#include "anchoring/planar_grid.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/errors.hpp"

namespace anchoring {

namespace {

constexpr pgm::EnumName<AssociationMethod> kAssociationMethodNames[] = {
    {AssociationMethod::kHungarian, "hungarian"}, {AssociationMethod::kNearestNeighbour, "nearest-neighbour"}};

}  // namespace

std::string to_string(AssociationMethod m) {
  return std::string(pgm::name_of(kAssociationMethodNames, m, "nearest-neighbour"));
}

AssociationMethod parse_association_method(std::string_view name) {
  return pgm::parse_name<pgm::OptionsError>(kAssociationMethodNames, name, "association method",
                                            pgm::kExpectedFoundMessage);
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
          throw AssignmentError("association: similarity(" + std::to_string(r) + ", " + std::to_string(c) +
                                ") is not finite");
        }
      }
    }
    std::vector<char> taken(static_cast<std::size_t>(m), 0);
    for (std::size_t i = 0; i < n; ++i) {
      int best = -1;
      for (int j = 0; j < m; ++j) {
        if (taken[static_cast<std::size_t>(j)]) continue;
        if (best < 0 || similarity(static_cast<Eigen::Index>(i), j) < similarity(static_cast<Eigen::Index>(i), best)) {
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

namespace {

// Validated pairs sorted by (object, anchor); the result with every object
// unassigned.
std::span<const GatedPair> checked_pairs(int objects, int anchors, std::span<const GatedPair> pairs,
                                         const AssociationOptions& options, AssociationResult& result,
                                         std::vector<GatedPair>& copy) {
  options.validate();
  if (objects < 0 || anchors < 0) throw std::invalid_argument("association: negative object or anchor count");
  const auto n = static_cast<std::size_t>(objects);
  result.anchor_of_object.assign(n, -1);
  result.proposed_anchor_of_object.assign(n, -1);
  result.similarity_of_object.assign(n, std::numeric_limits<double>::quiet_NaN());
  for (const GatedPair& p : pairs) {
    if (p.object < 0 || p.object >= objects || p.anchor < 0 || p.anchor >= anchors) {
      throw std::invalid_argument("association: gated pair (" + std::to_string(p.object) + ", " +
                                  std::to_string(p.anchor) + ") out of range");
    }
    if (!std::isfinite(p.similarity)) {
      throw AssignmentError("association: similarity(" + std::to_string(p.object) + ", " + std::to_string(p.anchor) +
                            ") is not finite");
    }
  }
  const auto before = [](const GatedPair& a, const GatedPair& b) {
    return a.object != b.object ? a.object < b.object : a.anchor < b.anchor;
  };
  // Sorted pairs, as the frame gives them, are used in place: copying them
  // would allocate (and, past the C library's mmap threshold, fault in) a
  // fresh block per frame.
  std::span<const GatedPair> sorted = pairs;
  if (!std::is_sorted(pairs.begin(), pairs.end(), before)) {
    copy.assign(pairs.begin(), pairs.end());
    std::sort(copy.begin(), copy.end(), before);
    sorted = copy;
  }
  for (std::size_t k = 1; k < sorted.size(); ++k) {
    if (sorted[k].object == sorted[k - 1].object && sorted[k].anchor == sorted[k - 1].anchor) {
      throw std::invalid_argument("association: gated pair (" + std::to_string(sorted[k].object) + ", " +
                                  std::to_string(sorted[k].anchor) + ") given twice");
    }
  }
  return sorted;
}

// Each object in turn takes its most similar free gated anchor.
void nearest_neighbour(std::size_t n, std::size_t m, std::span<const GatedPair> sorted,
                       const AssociationOptions& options, AssociationResult& result) {
  std::vector<char> taken(m, 0);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    int best = -1;
    double best_s = 0.0;
    for (; k < sorted.size() && sorted[k].object == static_cast<int>(i); ++k) {
      const GatedPair& p = sorted[k];
      if (taken[static_cast<std::size_t>(p.anchor)]) continue;
      if (best < 0 || p.similarity < best_s) {
        best = p.anchor;
        best_s = p.similarity;
      }
    }
    if (best < 0) continue;
    result.proposed_anchor_of_object[i] = best;
    result.similarity_of_object[i] = best_s;
    // A rejected proposal leaves the anchor free for later objects.
    if (best_s < options.threshold) {
      taken[static_cast<std::size_t>(best)] = 1;
      result.anchor_of_object[i] = best;
    }
  }
}

// One assignment over `rows` x `cols` (global indices) with the pairs of
// `pairs` that fall in it: cost min(s, threshold), a missing pair the
// threshold.
void assign_block(std::span<const int> rows, std::span<const int> cols, const std::vector<int>& local_row,
                  const std::vector<int>& local_col, std::span<const GatedPair* const> pairs,
                  const AssociationOptions& options, AssociationResult& result) {
  const double t = options.threshold;
  if (rows.size() == 1 && cols.size() == 1) {
    // One object and one anchor: their pair is accepted when it is below the
    // threshold, as the 1 x 1 assignment would.
    if (pairs.size() == 1 && pairs.front()->similarity < t) {
      const auto i = static_cast<std::size_t>(rows.front());
      result.proposed_anchor_of_object[i] = cols.front();
      result.similarity_of_object[i] = pairs.front()->similarity;
      result.anchor_of_object[i] = cols.front();
    }
    return;
  }
  Eigen::MatrixXd cost =
      Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()), t);
  Eigen::MatrixXd similarity =
      Eigen::MatrixXd::Constant(cost.rows(), cost.cols(), std::numeric_limits<double>::quiet_NaN());
  for (const GatedPair* p : pairs) {
    const Eigen::Index r = local_row[static_cast<std::size_t>(p->object)];
    const Eigen::Index q = local_col[static_cast<std::size_t>(p->anchor)];
    cost(r, q) = std::min(p->similarity, t);
    similarity(r, q) = p->similarity;
  }
  const AssignmentResult a = solve_assignment(cost);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int q = a.column_of_row[r];
    if (q < 0) continue;
    const double sim = similarity(static_cast<Eigen::Index>(r), q);
    if (!(sim < t)) continue;  // a missing or rejected pair: Discover
    const auto i = static_cast<std::size_t>(rows[r]);
    result.proposed_anchor_of_object[i] = cols[static_cast<std::size_t>(q)];
    result.similarity_of_object[i] = sim;
    result.anchor_of_object[i] = cols[static_cast<std::size_t>(q)];
  }
}

// The proposal of each object left to Discover: its most similar gated
// anchor that no accepted pair took (the first on ties). By the optimality of
// the assignment its similarity is at or above the threshold.
void propose_the_rest(std::size_t n, std::size_t m, std::span<const GatedPair> sorted, AssociationResult& result) {
  std::vector<char> taken(m, 0);
  for (int j : result.anchor_of_object) {
    if (j >= 0) taken[static_cast<std::size_t>(j)] = 1;
  }
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool open = result.anchor_of_object[i] < 0;
    for (; k < sorted.size() && sorted[k].object == static_cast<int>(i); ++k) {
      const GatedPair& p = sorted[k];
      if (!open || taken[static_cast<std::size_t>(p.anchor)]) continue;
      if (result.proposed_anchor_of_object[i] < 0 || p.similarity < result.similarity_of_object[i]) {
        result.proposed_anchor_of_object[i] = p.anchor;
        result.similarity_of_object[i] = p.similarity;
      }
    }
  }
}

}  // namespace

namespace {

// The Hungarian assignment of the gated problem: on each component of the
// pairs below the threshold (`split`), or once over the whole matrix.
void assign_gated(std::size_t n, std::size_t m, std::span<const GatedPair> sorted, const AssociationOptions& options,
                  bool split, AssociationResult& result) {
  if (!split) {
    if (n == 0 || m == 0) return;
    std::vector<int> rows(n), cols(m);
    std::iota(rows.begin(), rows.end(), 0);
    std::iota(cols.begin(), cols.end(), 0);
    std::vector<const GatedPair*> all;
    for (const GatedPair& p : sorted) all.push_back(&p);
    assign_block(rows, cols, rows, cols, all, options, result);
    return;
  }
  // Components of the bipartite graph: objects are nodes 0..n-1, anchors
  // n..n+m-1.
  std::vector<int> parent(n + m);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) {
      parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
      v = parent[static_cast<std::size_t>(v)];
    }
    return v;
  };
  // A pair at or above the threshold costs as much as no pair: it joins no
  // component.
  const int objects = static_cast<int>(n);
  for (const GatedPair& p : sorted) {
    if (!(p.similarity < options.threshold)) continue;
    const int a = root(p.object);
    const int b = root(objects + p.anchor);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  // Rows, columns and pairs of each component, in increasing order, in flat
  // arrays (component c's at [start[c], start[c + 1])).
  const std::size_t nodes = n + m;
  std::vector<int> comp(nodes);
  std::vector<std::size_t> node_start(nodes + 1, 0), pair_start(nodes + 1, 0);
  for (std::size_t v = 0; v < nodes; ++v) {
    comp[v] = root(static_cast<int>(v));
    ++node_start[static_cast<std::size_t>(comp[v]) + 1];
  }
  for (const GatedPair& p : sorted) {
    if (p.similarity < options.threshold)
      ++pair_start[static_cast<std::size_t>(comp[static_cast<std::size_t>(p.object)]) + 1];
  }
  for (std::size_t c = 0; c < nodes; ++c) {
    node_start[c + 1] += node_start[c];
    pair_start[c + 1] += pair_start[c];
  }
  // Each component's objects, then its anchors (the object nodes come
  // first), so rows and columns are two consecutive runs.
  std::vector<int> members(nodes);
  std::vector<std::size_t> fill(node_start.begin(), node_start.end() - 1);
  std::vector<std::size_t> rows_end(nodes);
  std::vector<int> local_row(n), local_col(m);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<std::size_t>(comp[i]);
    local_row[i] = static_cast<int>(fill[c] - node_start[c]);
    members[fill[c]++] = static_cast<int>(i);
  }
  for (std::size_t c = 0; c < nodes; ++c) rows_end[c] = fill[c];
  for (std::size_t j = 0; j < m; ++j) {
    const auto c = static_cast<std::size_t>(comp[n + j]);
    local_col[j] = static_cast<int>(fill[c] - rows_end[c]);
    members[fill[c]++] = static_cast<int>(j);
  }
  std::vector<const GatedPair*> pairs(pair_start.back());
  std::vector<std::size_t> next_pair(pair_start.begin(), pair_start.end() - 1);
  for (const GatedPair& p : sorted) {
    if (p.similarity < options.threshold)
      pairs[next_pair[static_cast<std::size_t>(comp[static_cast<std::size_t>(p.object)])]++] = &p;
  }
  const std::span<const int> all_members(members);
  const std::span<const GatedPair* const> all_pairs(pairs);
  for (std::size_t c = 0; c < nodes; ++c) {
    if (pair_start[c] == pair_start[c + 1]) continue;
    assign_block(all_members.subspan(node_start[c], rows_end[c] - node_start[c]),
                 all_members.subspan(rows_end[c], node_start[c + 1] - rows_end[c]), local_row, local_col,
                 all_pairs.subspan(pair_start[c], pair_start[c + 1] - pair_start[c]), options, result);
  }
}

AssociationResult associate_gated_impl(int objects, int anchors, std::span<const GatedPair> pairs,
                                       const AssociationOptions& options, bool split) {
  AssociationResult result;
  std::vector<GatedPair> copy;
  const std::span<const GatedPair> sorted = checked_pairs(objects, anchors, pairs, options, result, copy);
  const auto n = static_cast<std::size_t>(objects);
  const auto m = static_cast<std::size_t>(anchors);
  if (options.method == AssociationMethod::kNearestNeighbour) {
    nearest_neighbour(n, m, sorted, options, result);
    return result;
  }
  assign_gated(n, m, sorted, options, split, result);
  propose_the_rest(n, m, sorted, result);
  return result;
}

}  // namespace

AssociationResult associate_gated(int objects, int anchors, std::span<const GatedPair> pairs,
                                  const AssociationOptions& options) {
  return associate_gated_impl(objects, anchors, pairs, options, /*split=*/true);
}

AssociationResult associate_gated_dense(int objects, int anchors, std::span<const GatedPair> pairs,
                                        const AssociationOptions& options) {
  return associate_gated_impl(objects, anchors, pairs, options, /*split=*/false);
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
  // Each object against the anchors near it (a planar grid), in anchor order.
  PlanarGrid anchor_grid;
  anchor_grid.build(anchors, options.max_offset);
  std::vector<int> near;
  for (std::size_t i = 0; i < n; ++i) {
    near.clear();
    anchor_grid.for_each_candidate(objects[i], [&](int j) { near.push_back(j); });
    std::sort(near.begin(), near.end());
    for (int jj : near) {
      const auto j = static_cast<std::size_t>(jj);
      const int ci = object_classes[i];
      const int cj = anchor_classes[j];
      if (ci >= 0 && cj >= 0 && ci != cj) continue;
      const Eigen::Vector2d d = (anchors[j] - objects[i]).head<2>();
      if (d.squaredNorm() <= r2) pairs.push_back({i, d});
    }
  }
  const double t2 = options.tolerance * options.tolerance;
  std::vector<int> last_vote(n, -1);
  // The pairs' offsets in a grid of the tolerance's size: a vote looks only
  // at the offsets near it.
  std::vector<Eigen::Vector3d> offsets;
  offsets.reserve(pairs.size());
  for (const Pair& p : pairs) offsets.emplace_back(p.offset.x(), p.offset.y(), 0.0);
  PlanarGrid offset_grid;
  offset_grid.build(offsets, options.tolerance);
  // Objects with a pair within the tolerance of `t` (a count, so the order in
  // which the pairs are visited does not matter).
  auto support = [&](const Eigen::Vector2d& t, int vote) {
    int count = 0;
    offset_grid.for_each_candidate(Eigen::Vector3d(t.x(), t.y(), 0.0), [&](int k) {
      const Pair& p = pairs[static_cast<std::size_t>(k)];
      if (last_vote[p.object] == vote || (p.offset - t).squaredNorm() > t2) return;
      last_vote[p.object] = vote;
      ++count;
    });
    return count;
  };
  int vote = 0;
  const int without = support(Eigen::Vector2d::Zero(), vote++);
  int best = -1;
  std::size_t best_pair = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    // The pairs near the offset, and the objects, bound its support: when
    // they cannot beat the best so far, the count is not needed (many pairs
    // share one offset).
    const Eigen::Vector3d t(pairs[k].offset.x(), pairs[k].offset.y(), 0.0);
    if (best >= 0 && static_cast<int>(std::min(offset_grid.count_candidates(t), n)) <= best) continue;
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
