#include "binary_cut.hpp"

#include <cassert>
#include <cstddef>

// GCC 12 reports a false -Wmaybe-uninitialized inside Boost's edge iterators
// when the max-flow is inlined here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

namespace pgm::detail {

namespace {

using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;

struct VertexData {
  boost::default_color_type color = boost::white_color;
  long distance = 0;
  Traits::edge_descriptor predecessor;
};

struct EdgeData {
  double capacity = 0.0;
  double residual = 0.0;
  Traits::edge_descriptor reverse;
};

using FlowGraph =
    boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, VertexData, EdgeData>;

void add_arc_pair(FlowGraph& g, std::size_t a, std::size_t b, double cap_ab, double cap_ba) {
  const auto ab = boost::add_edge(a, b, g).first;
  const auto ba = boost::add_edge(b, a, g).first;
  g[ab].capacity = cap_ab;
  g[ba].capacity = cap_ba;
  g[ab].reverse = ba;
  g[ba].reverse = ab;
}

}  // namespace

BinaryCut::BinaryCut(int num_nodes) : unary_(static_cast<std::size_t>(num_nodes), 0.0) {}

void BinaryCut::add_unary(int v, double e0, double e1) {
  constant_ += e0;
  unary_[static_cast<std::size_t>(v)] += e1 - e0;
}

double BinaryCut::add_pairwise(int i, int j, double e00, double e01, double e10, double e11,
                               Keep keep) {
  assert(i != j);
  double raised = 0.0;
  const double excess = submodularity_excess(e00, e01, e10, e11);
  if (excess > 0.0) {
    raised = excess;
    if (keep == Keep::k01) {
      e10 += excess;
    } else if (keep == Keep::k10) {
      e01 += excess;
    } else {
      e01 += 0.5 * excess;
      e10 = e00 + e11 - e01;
    }
  }
  // E = e00 + (e10 - e00) x_i + (e11 - e10) x_j + (e01 + e10 - e00 - e11)(1 - x_i) x_j
  constant_ += e00;
  unary_[static_cast<std::size_t>(i)] += e10 - e00;
  unary_[static_cast<std::size_t>(j)] += e11 - e10;
  const double lambda = e01 + e10 - e00 - e11;
  if (lambda > 0.0) arcs_.push_back({i, j, lambda});
  return raised;
}

double BinaryCut::minimise(std::vector<int>& labels) const {
  const std::size_t n = unary_.size();
  labels.assign(n, 0);
  FlowGraph g(n + 2);
  const std::size_t s = n;
  const std::size_t t = n + 1;
  double value = constant_;
  for (std::size_t v = 0; v < n; ++v) {
    const double u = unary_[v];
    if (u > 0.0) {
      add_arc_pair(g, s, v, u, 0.0);  // cut when v is on the sink side (x = 1)
    } else if (u < 0.0) {
      value += u;                      // u x = u + (-u)(1 - x)
      add_arc_pair(g, v, t, -u, 0.0);  // cut when v is on the source side (x = 0)
    }
  }
  for (const Arc& a : arcs_) {
    add_arc_pair(g, static_cast<std::size_t>(a.i), static_cast<std::size_t>(a.j), a.capacity, 0.0);
  }
  const double flow = boost::boykov_kolmogorov_max_flow(
      g, boost::get(&EdgeData::capacity, g), boost::get(&EdgeData::residual, g),
      boost::get(&EdgeData::reverse, g), boost::get(&VertexData::predecessor, g),
      boost::get(&VertexData::color, g), boost::get(&VertexData::distance, g),
      boost::get(boost::vertex_index, g), s, t);
  // The source side of the minimum cut is the search tree grown from s.
  const auto source_color = g[s].color;
  for (std::size_t v = 0; v < n; ++v) labels[v] = (g[v].color == source_color) ? 0 : 1;
  return value + flow;
}

}  // namespace pgm::detail

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
