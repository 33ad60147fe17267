#pragma once
// Synthetic scene-graph datasets for the CRF benchmarks: nodes scattered on a
// 1 m x 1 m "table", an edge between nodes closer than a context range,
// random features, and labels drawn from a random "true" CRF by Gibbs
// sampling so that training sees a learnable signal.

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm_bench {

struct SceneShape {
  int classes = 9;
  int node_features = 8;
  int edge_features = 6;   // raw columns
  bool edge_bias = false;  // add the model's bias on top
  int nodes = 20;
  double context_range = 0.35;  // m; about 6 neighbours per node on average for 20 nodes
  int groups = 15;
  int gibbs_sweeps = 30;
};

inline pgm::CrfModel shape_model(const SceneShape& s, pgm::UnaryMode mode = pgm::UnaryMode::kConfidenceScaled) {
  pgm::NodeType nt;
  nt.name = "object";
  for (int c = 0; c < s.classes; ++c) nt.classes.push_back(std::string("class").append(std::to_string(c)));
  for (int f = 0; f < s.node_features; ++f) nt.features.push_back(std::string("f").append(std::to_string(f)));
  nt.unary_mode = mode;
  pgm::EdgeType et;
  et.name = "near";
  for (int f = 0; f < s.edge_features; ++f) et.features.push_back(std::string("g").append(std::to_string(f)));
  et.bias = s.edge_bias;
  return pgm::CrfModel({nt}, {et});
}

inline std::vector<pgm::LabelledCrfGraph> make_scenes(const SceneShape& s, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  pgm::CrfModel truth = shape_model(s);
  {
    std::vector<double> w(static_cast<std::size_t>(truth.num_parameters()));
    for (std::size_t k = 0; k < w.size(); ++k)
      w[k] = normal(rng) * (static_cast<int>(k) < truth.num_node_parameters() ? 0.8 : 0.15);
    truth.set_parameters(w);
  }
  // Per-class feature means so that node features carry class information.
  std::vector<std::vector<double>> class_mean(static_cast<std::size_t>(s.classes));
  for (auto& m : class_mean)
    for (int f = 0; f < s.node_features; ++f) m.push_back(normal(rng));

  std::vector<pgm::LabelledCrfGraph> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int g = 0; g < count; ++g) {
    pgm::LabelledCrfGraph lg;
    lg.group = "scene" + std::to_string(g % s.groups);
    std::vector<double> x(static_cast<std::size_t>(s.nodes)), y(static_cast<std::size_t>(s.nodes));
    std::vector<int> hidden(static_cast<std::size_t>(s.nodes));
    for (int i = 0; i < s.nodes; ++i) {
      x[static_cast<std::size_t>(i)] = uni(rng);
      y[static_cast<std::size_t>(i)] = uni(rng);
      hidden[static_cast<std::size_t>(i)] = static_cast<int>(uni(rng) * s.classes) % s.classes;
      pgm::CrfNode n;
      const auto& m = class_mean[static_cast<std::size_t>(hidden[static_cast<std::size_t>(i)])];
      for (int f = 0; f < s.node_features; ++f) n.features.push_back(m[static_cast<std::size_t>(f)] + normal(rng));
      // A noisy local recogniser: mass on the hidden class, the rest spread.
      double sum = 0.0;
      for (int c = 0; c < s.classes; ++c) {
        const double v = uni(rng) + (c == hidden[static_cast<std::size_t>(i)] ? 1.5 : 0.0);
        n.confidence.push_back(v);
        sum += v;
      }
      for (double& v : n.confidence) v /= sum;
      lg.graph.nodes.push_back(std::move(n));
    }
    for (int i = 0; i < s.nodes; ++i)
      for (int j = i + 1; j < s.nodes; ++j) {
        const double dx = x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(j)];
        const double dy = y[static_cast<std::size_t>(i)] - y[static_cast<std::size_t>(j)];
        const double d = std::sqrt(dx * dx + dy * dy);
        if (d >= s.context_range) continue;
        pgm::CrfEdge e;
        e.first = i;
        e.second = j;
        e.features.push_back(d);
        for (int f = 1; f < s.edge_features; ++f) e.features.push_back(normal(rng));
        lg.graph.edges.push_back(std::move(e));
      }
    // Gibbs sampling from the true CRF, started at the hidden classes.
    const pgm::PairwiseModel pm = pgm::instantiate_pairwise(truth, lg.graph);
    std::vector<int> a = hidden;
    std::vector<double> p(static_cast<std::size_t>(s.classes));
    for (int sweep = 0; sweep < s.gibbs_sweeps; ++sweep)
      for (int i = 0; i < s.nodes; ++i) {
        const auto u = pm.unary(i);
        double mx = -INFINITY;
        for (int l = 0; l < s.classes; ++l) {
          double v = u[static_cast<std::size_t>(l)];
          for (const auto& inc : pm.incident(i)) {
            const int o = a[static_cast<std::size_t>(inc.other)];
            v += inc.is_first ? pm.edge_value(inc.edge, l, o) : pm.edge_value(inc.edge, o, l);
          }
          p[static_cast<std::size_t>(l)] = v;
          mx = std::max(mx, v);
        }
        double z = 0.0;
        for (double& v : p) z += (v = std::exp(v - mx));
        double r = uni(rng) * z;
        int l = 0;
        while (l + 1 < s.classes && (r -= p[static_cast<std::size_t>(l)]) > 0.0) ++l;
        a[static_cast<std::size_t>(i)] = l;
      }
    lg.labels = a;
    out.push_back(std::move(lg));
  }
  return out;
}

}  // namespace pgm_bench
