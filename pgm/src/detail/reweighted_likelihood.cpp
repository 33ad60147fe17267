#include "reweighted_likelihood.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace pgm::detail {

namespace {

constexpr std::size_t uz(std::int64_t x) { return static_cast<std::size_t>(x); }

// Joint labels of a graph's clamped variables at most: each is one run of
// message passing per evaluation.
constexpr std::int64_t kMaxConfigurations = std::int64_t{1} << 16;

}  // namespace

std::vector<int> loop_clamping_set(int num_nodes, std::span<const int> first, std::span<const int> second,
                                   int max_clamped) {
  const auto n = uz(num_nodes);
  std::vector<int> clamped;
  std::vector<bool> removed(n, false);
  std::vector<int> degree(n);
  while (static_cast<int>(clamped.size()) < max_clamped) {
    // The 2-core of the graph without the clamped nodes: strip nodes of
    // degree <= 1 until none is left; what remains lies on or between cycles.
    std::vector<bool> alive(n);
    for (std::size_t i = 0; i < n; ++i) alive[i] = !removed[i];
    for (bool stripped = true; stripped;) {
      stripped = false;
      std::fill(degree.begin(), degree.end(), 0);
      for (std::size_t e = 0; e < first.size(); ++e)
        if (alive[uz(first[e])] && alive[uz(second[e])]) {
          ++degree[uz(first[e])];
          ++degree[uz(second[e])];
        }
      for (std::size_t i = 0; i < n; ++i)
        if (alive[i] && degree[i] <= 1) {
          alive[i] = false;
          stripped = true;
        }
    }
    int best = -1;
    for (std::size_t i = 0; i < n; ++i)
      if (alive[i] && (best < 0 || degree[i] > degree[uz(best)])) best = static_cast<int>(i);
    if (best < 0) break;  // a forest is left
    clamped.push_back(best);
    removed[uz(best)] = true;
  }
  return clamped;
}

ReweightedLikelihood::ReweightedLikelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                           const ObjectiveOptions& options, std::string name,
                                           const EdgeAppearance& appearance)
    : GraphObjective(model, graphs, options, std::move(name)) {
  if (!options.class_weights.empty())
    throw OptionsError("ObjectiveOptions.class_weights: not defined for the " + this->name() +
                       " objective (-log P(y | x) of a whole graph does not split into node terms); use the "
                       "pseudo-likelihood or max-margin objective for class weights");
  clamping_.resize(uz(num_graphs()));
  message_offset_.push_back(0);
  for (int g = 0; g < num_graphs(); ++g) {
    Clamping& c = clamping_[uz(g)];
    const int n = num_nodes(g);
    const int m = num_edges(g);
    std::vector<int> first(uz(m));
    std::vector<int> second(uz(m));
    for (int k = 0; k < m; ++k) {
      first[uz(k)] = edge_first(g, k);
      second[uz(k)] = edge_second(g, k);
    }
    c.clamped = loop_clamping_set(n, first, second, options.bp_clamped_variables);
    c.position.assign(uz(n), -1);
    c.rest_index.assign(uz(n), -1);
    c.rest_offset.assign(uz(n), -1);
    for (std::size_t q = 0; q < c.clamped.size(); ++q) {
      c.position[uz(c.clamped[q])] = static_cast<int>(q);
      c.configurations *= num_classes(g, c.clamped[q]);
      if (c.configurations > kMaxConfigurations)
        throw OptionsError("ObjectiveOptions.bp_clamped_variables: clamping " + std::to_string(c.clamped.size()) +
                           " variables of " + graph_name(g) + " gives more than " + std::to_string(kMaxConfigurations) +
                           " message-passing runs per evaluation; clamp fewer variables");
    }
    // The rest keeps the graph's node and edge order, so without clamping
    // its layouts are those of GraphScores.
    std::vector<int> classes;
    std::vector<std::int64_t> unary;
    for (int i = 0; i < n; ++i) {
      if (c.position[uz(i)] >= 0) continue;
      c.rest_index[uz(i)] = static_cast<int>(c.rest.size());
      c.rest_offset[uz(i)] = c.rest_unary_size;
      c.rest.push_back(i);
      classes.push_back(num_classes(g, i));
      unary.push_back(c.rest_unary_size);
      c.rest_unary_size += num_classes(g, i);
    }
    std::vector<int> rest_first;
    std::vector<int> rest_second;
    std::vector<std::int64_t> pairwise;
    for (int k = 0; k < m; ++k) {
      const int i = first[uz(k)];
      const int j = second[uz(k)];
      const bool ci = c.position[uz(i)] >= 0;
      const bool cj = c.position[uz(j)] >= 0;
      if (ci && cj) {
        c.clamped_edges.push_back(k);
      } else if (ci || cj) {
        c.boundary_edges.push_back(k);
      } else {
        c.rest_edges.push_back(k);
        rest_first.push_back(c.rest_index[uz(i)]);
        rest_second.push_back(c.rest_index[uz(j)]);
        pairwise.push_back(c.rest_pairwise_size);
        c.rest_pairwise_size += static_cast<std::int64_t>(num_classes(g, i)) * num_classes(g, j);
      }
    }
    std::vector<double> rho = appearance(static_cast<int>(c.rest.size()), rest_first, rest_second);
    c.bp = std::make_unique<ReweightedBp>(std::move(classes), std::move(unary), std::move(rest_first),
                                          std::move(rest_second), std::move(pairwise), std::move(rho));
    message_offset_.push_back(message_offset_.back() + c.configurations * c.bp->num_message_entries());
  }
  messages_.resize(uz(message_offset_.back()));
  for (int g = 0; g < num_graphs(); ++g) {
    const Clamping& c = clamping_[uz(g)];
    const auto size = uz(c.bp->num_message_entries());
    for (std::int64_t q = 0; q < c.configurations; ++q)
      c.bp->uniform_messages(std::span<double>(messages_).subspan(uz(message_offset_[uz(g)]) + uz(q) * size, size));
  }
}

double ReweightedLikelihood::graph_loss(int g, const GraphScores& scores, std::span<double> gradient) const {
  if (num_nodes(g) == 0) return 0.0;
  const Clamping& c = clamping_[uz(g)];
  const ReweightedBp& bp = *c.bp;
  const auto message_size = uz(bp.num_message_entries());
  const auto messages = [&](std::int64_t q) {
    const std::span<double> m =
        std::span<double>(messages_).subspan(uz(message_offset_[uz(g)]) + uz(q) * message_size, message_size);
    if (!options().bp_warm_start) bp.uniform_messages(m);
    return m;
  };
  ReweightedBpOptions o;
  o.max_iterations = options().bp_max_iterations;
  o.tolerance = options().bp_tolerance;
  o.damping = options().bp_damping;
  const bool with_gradient = !gradient.empty();

  if (c.clamped.empty()) {
    std::vector<double> node_beliefs(scores.unary.size());
    std::vector<double> edge_beliefs(scores.pairwise.size());
    const ReweightedBpResult r = bp.solve(scores.unary, scores.pairwise, o, messages(0), node_beliefs, edge_beliefs);
    if (with_gradient) add_expected_minus_truth(g, node_beliefs, edge_beliefs, gradient);
    return r.log_z - truth_score(g, scores);
  }

  const auto table = [&](int k) { return scores.pairwise.data() + pairwise_offset(g, k); };
  const auto theta = [&](int i) { return scores.unary.data() + unary_offset(g, i); };
  std::vector<double> unary(uz(c.rest_unary_size));
  std::vector<double> pairwise(uz(c.rest_pairwise_size));
  for (std::size_t r = 0, off = 0; r < c.rest_edges.size(); ++r) {
    const int k = c.rest_edges[r];
    const auto cells = uz(num_classes(g, edge_first(g, k)) * num_classes(g, edge_second(g, k)));
    std::copy_n(table(k), cells, pairwise.data() + off);
    off += cells;
  }
  const std::vector<double> tables = bp.edge_tables(pairwise);  // the same for every clamped label
  std::vector<double> node_beliefs(unary.size());
  std::vector<double> edge_beliefs(pairwise.size());
  std::vector<double> node_sum(with_gradient ? scores.unary.size() : 0, 0.0);
  std::vector<double> edge_sum(with_gradient ? scores.pairwise.size() : 0, 0.0);
  std::vector<int> x(c.clamped.size(), 0);  // the clamped labels, the first fastest
  // log sum_x exp A(x) = top + log(total), with every sum scaled by exp(-top).
  double top = -std::numeric_limits<double>::infinity();
  double total = 0.0;
  for (std::int64_t q = 0; q < c.configurations; ++q) {
    double constant = 0.0;
    for (std::size_t p = 0; p < c.clamped.size(); ++p) constant += theta(c.clamped[p])[x[p]];
    for (std::size_t r = 0, off = 0; r < c.rest.size(); ++r) {
      const int k = num_classes(g, c.rest[r]);
      std::copy_n(theta(c.rest[r]), k, unary.data() + off);
      off += uz(k);
    }
    for (int k : c.boundary_edges) {
      const int i = edge_first(g, k);
      const int j = edge_second(g, k);
      const int ki = num_classes(g, i);
      const double* t = table(k);
      if (c.position[uz(i)] >= 0) {
        double* u = unary.data() + c.rest_offset[uz(j)];
        for (int b = 0; b < num_classes(g, j); ++b) u[b] += t[x[uz(c.position[uz(i)])] + ki * b];
      } else {
        double* u = unary.data() + c.rest_offset[uz(i)];
        for (int a = 0; a < ki; ++a) u[a] += t[a + ki * x[uz(c.position[uz(j)])]];
      }
    }
    for (int k : c.clamped_edges) {
      const int i = edge_first(g, k);
      const int j = edge_second(g, k);
      constant += table(k)[x[uz(c.position[uz(i)])] + num_classes(g, i) * x[uz(c.position[uz(j)])]];
    }
    const ReweightedBpResult r = bp.solve(unary, pairwise, tables, o, messages(q), node_beliefs, edge_beliefs);
    const double a = constant + r.log_z;
    if (a > top) {
      const double scale = std::isfinite(top) ? std::exp(top - a) : 0.0;
      total *= scale;
      for (double& v : node_sum) v *= scale;
      for (double& v : edge_sum) v *= scale;
      top = a;
    }
    const double weight = std::exp(a - top);
    total += weight;
    if (with_gradient) {
      for (std::size_t p = 0; p < c.clamped.size(); ++p) node_sum[uz(unary_offset(g, c.clamped[p]) + x[p])] += weight;
      for (std::size_t rr = 0, off = 0; rr < c.rest.size(); ++rr) {
        const int k = num_classes(g, c.rest[rr]);
        double* dst = node_sum.data() + unary_offset(g, c.rest[rr]);
        for (int l = 0; l < k; ++l) dst[l] += weight * node_beliefs[off + uz(l)];
        off += uz(k);
      }
      for (std::size_t rr = 0, off = 0; rr < c.rest_edges.size(); ++rr) {
        const int k = c.rest_edges[rr];
        const auto cells = uz(num_classes(g, edge_first(g, k)) * num_classes(g, edge_second(g, k)));
        double* dst = edge_sum.data() + pairwise_offset(g, k);
        for (std::size_t cell = 0; cell < cells; ++cell) dst[cell] += weight * edge_beliefs[off + cell];
        off += cells;
      }
      for (int k : c.boundary_edges) {
        const int i = edge_first(g, k);
        const int j = edge_second(g, k);
        const int ki = num_classes(g, i);
        double* dst = edge_sum.data() + pairwise_offset(g, k);
        if (c.position[uz(i)] >= 0) {
          const double* mu = node_beliefs.data() + c.rest_offset[uz(j)];
          for (int b = 0; b < num_classes(g, j); ++b) dst[x[uz(c.position[uz(i)])] + ki * b] += weight * mu[b];
        } else {
          const double* mu = node_beliefs.data() + c.rest_offset[uz(i)];
          for (int aa = 0; aa < ki; ++aa) dst[aa + ki * x[uz(c.position[uz(j)])]] += weight * mu[aa];
        }
      }
      for (int k : c.clamped_edges) {
        const int i = edge_first(g, k);
        const int j = edge_second(g, k);
        edge_sum[uz(pairwise_offset(g, k) + x[uz(c.position[uz(i)])] + num_classes(g, i) * x[uz(c.position[uz(j)])])] +=
            weight;
      }
    }
    for (std::size_t p = 0; p < x.size() && ++x[p] == num_classes(g, c.clamped[p]); ++p) x[p] = 0;
  }
  const double log_z = top + std::log(total);
  if (with_gradient) {
    const double inv = 1.0 / total;
    for (double& v : node_sum) v *= inv;
    for (double& v : edge_sum) v *= inv;
    add_expected_minus_truth(g, node_sum, edge_sum, gradient);
  }
  return log_z - truth_score(g, scores);
}

}  // namespace pgm::detail
