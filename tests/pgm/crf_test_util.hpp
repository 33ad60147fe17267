#pragma once
// Small CRF models and datasets shared by the CRF tests: random models of
// every unary mode and tie kind, random scene graphs, exact sampling and
// exact MAP by enumeration (independent of the library's solvers).

#include <cmath>
#include <random>
#include <vector>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/crf_model.hpp"

namespace pgm::testing {

/// One node type (K classes, `node_features` features, optional bias) and one
/// edge type from it to itself with `edge_features` features plus a bias;
/// the first edge feature gets `tie` (a transpose ties it to the second).
inline CrfModel small_model(int k, int node_features, int edge_features, UnaryMode mode, TieKind tie,
                            bool node_bias = true) {
  NodeType nt;
  nt.name = "object";
  for (int c = 0; c < k; ++c) nt.classes.push_back("c" + std::to_string(c));
  for (int f = 0; f < node_features; ++f) nt.features.push_back("f" + std::to_string(f));
  nt.bias = node_bias;
  nt.unary_mode = mode;
  nt.confidence_floor = 1e-3;
  EdgeType et;
  et.name = "near";
  for (int f = 0; f < edge_features; ++f) et.features.push_back("g" + std::to_string(f));
  et.bias = true;
  et.ties.assign(static_cast<std::size_t>(edge_features + 1), WeightTie{});
  if (edge_features > 0) {
    et.ties[0].kind = tie;
    if (tie == TieKind::kTranspose) et.ties[0].source = 1;
  }
  return CrfModel({nt}, {et});
}

inline void randomize_weights(CrfModel& model, std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> n(0.0, scale);
  std::vector<double> w(static_cast<std::size_t>(model.num_parameters()));
  for (double& x : w) x = n(rng);
  model.set_parameters(w);
}

/// A random graph of `n` nodes of type 0 with each pair (i < j) joined with
/// probability `p` (random direction), raw features ~ N(1, 2), confidences
/// (when `with_confidence`) a random distribution, with some exact zeros.
inline LabelledCrfGraph random_graph(const CrfModel& model, int n, double p, bool with_confidence, std::mt19937& rng,
                                     const std::string& group = "g") {
  std::normal_distribution<double> feat(1.0, 2.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const NodeType& nt = model.node_type(0);
  const EdgeType& et = model.edge_type(0);
  LabelledCrfGraph g;
  g.group = group;
  for (int i = 0; i < n; ++i) {
    CrfNode node;
    for (std::size_t f = 0; f < nt.features.size(); ++f) node.features.push_back(feat(rng));
    if (with_confidence) {
      double sum = 0.0;
      for (int c = 0; c < nt.num_classes(); ++c) {
        const double v = u(rng) < 0.2 ? 0.0 : u(rng);
        node.confidence.push_back(v);
        sum += v;
      }
      if (sum > 0.0)
        for (double& v : node.confidence) v /= sum;
    }
    g.graph.nodes.push_back(node);
    g.labels.push_back(static_cast<int>(u(rng) * nt.num_classes()) % nt.num_classes());
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (u(rng) >= p) continue;
      CrfEdge e;
      const bool flip = u(rng) < 0.5;
      e.first = flip ? j : i;
      e.second = flip ? i : j;
      for (std::size_t f = 0; f < et.features.size(); ++f) e.features.push_back(feat(rng));
      g.graph.edges.push_back(e);
    }
  return g;
}

/// Enumerates all assignments of a small factor graph (last variable
/// fastest): calls visit(assignment, log_score).
template <class Visit>
void enumerate(const FactorGraph& fg, Visit visit) {
  const int n = fg.num_variables();
  Assignment a(static_cast<std::size_t>(n), 0);
  while (true) {
    visit(a, fg.log_score(a));
    int v = n - 1;
    while (v >= 0 && ++a[static_cast<std::size_t>(v)] == fg.cardinality(v)) a[static_cast<std::size_t>(v--)] = 0;
    if (v < 0) break;
  }
}

/// Exact MAP by enumeration.
inline Assignment exact_map(const FactorGraph& fg) {
  Assignment best;
  double best_score = -INFINITY;
  enumerate(fg, [&](const Assignment& a, double s) {
    if (s > best_score) {
      best_score = s;
      best = a;
    }
  });
  return best;
}

/// An exact sample from P(Y | X) by enumeration.
inline Assignment exact_sample(const FactorGraph& fg, std::mt19937& rng) {
  std::vector<Assignment> states;
  std::vector<double> scores;
  double mx = -INFINITY;
  enumerate(fg, [&](const Assignment& a, double s) {
    states.push_back(a);
    scores.push_back(s);
    mx = std::max(mx, s);
  });
  double z = 0.0;
  for (double& s : scores) z += (s = std::exp(s - mx));
  double r = std::uniform_real_distribution<double>(0.0, z)(rng);
  for (std::size_t k = 0; k < states.size(); ++k) {
    r -= scores[k];
    if (r <= 0.0) return states[k];
  }
  return states.back();
}

/// `count` graphs of random_graph(truth, nodes, p, with_confidence), in the
/// groups "scene0", "scene1", ... "scene<groups - 1>" in turn, whose labels
/// are drawn exactly from `truth` (exact_sample).
inline std::vector<LabelledCrfGraph> sampled_graphs(const CrfModel& truth, int count, int nodes, double p,
                                                    bool with_confidence, int groups, std::mt19937& rng) {
  std::vector<LabelledCrfGraph> out;
  for (int g = 0; g < count; ++g) {
    LabelledCrfGraph lg = random_graph(truth, nodes, p, with_confidence, rng, "scene" + std::to_string(g % groups));
    lg.labels = exact_sample(instantiate(truth, lg.graph), rng);
    out.push_back(std::move(lg));
  }
  return out;
}

/// Share of the nodes of `data` whose exact MAP label under `model` is the
/// ground truth.
inline double map_accuracy(const CrfModel& model, const std::vector<LabelledCrfGraph>& data) {
  int correct = 0;
  int total = 0;
  for (const LabelledCrfGraph& g : data) {
    const Assignment a = exact_map(instantiate(model, g.graph));
    for (std::size_t i = 0; i < a.size(); ++i) {
      correct += a[i] == g.labels[i];
      ++total;
    }
  }
  return static_cast<double>(correct) / total;
}

}  // namespace pgm::testing
