#include "graph_objective.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <exception>
#include <string>
#include <thread>
#include <vector>

namespace pgm::detail {

namespace {

// Graphs per work unit. Fixed (not derived from the thread count) so that the
// order of the floating-point reduction, and hence the result, is the same
// for any number of threads. Whole-graph inference costs far more per graph
// than a pseudo-likelihood term, so the blocks are smaller than there.
constexpr int kBlockGraphs = 4;

}  // namespace

GraphObjective::GraphObjective(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                               const ObjectiveOptions& options, std::string name)
    : name_(std::move(name)), options_(options) {
  options_.validate();
  if (graphs.empty()) throw ModelError(name_ + ": the training set has no graphs");
  if (!options_.class_weights.empty()) {
    if (static_cast<int>(options_.class_weights.size()) != model.num_node_types())
      throw OptionsError("ObjectiveOptions.class_weights: one vector per node type expected (" +
                         std::to_string(model.num_node_types()) + "), got " +
                         std::to_string(options_.class_weights.size()));
    for (int t = 0; t < model.num_node_types(); ++t)
      if (static_cast<int>(options_.class_weights[static_cast<std::size_t>(t)].size()) !=
          model.node_type(t).num_classes())
        throw OptionsError("ObjectiveOptions.class_weights[" + std::to_string(t) +
                           "]: one weight per class of node type '" + model.node_type(t).name + "' expected");
  }
  num_parameters_ = model.num_parameters();
  num_node_parameters_ = model.num_node_parameters();
  for (int t = 0; t < model.num_node_types(); ++t) {
    unary_mode_.push_back(model.node_type(t).unary_mode);
    node_offset_.push_back(model.node_offset(t));
  }
  gradient_size_ = static_cast<std::size_t>(num_node_parameters_);
  for (int e = 0; e < model.num_edge_types(); ++e) {
    const auto idx = model.edge_parameter_index(e);
    edge_index_.emplace_back(idx.begin(), idx.end());
    dense_offset_.push_back(static_cast<std::int64_t>(gradient_size_));
    gradient_size_ += idx.size();
  }

  graph_node_.push_back(0);
  graph_edge_.push_back(0);
  for (std::size_t gi = 0; gi < graphs.size(); ++gi) {
    const LabelledCrfGraph& lg = graphs[gi];
    try {
      validate(model, lg);
    } catch (const ModelError& err) {
      throw ModelError(name_ + ": training graph " + std::to_string(gi) + " (group '" + lg.group + "'): " + err.what());
    }
    std::int64_t unary_size = 0;
    for (std::size_t i = 0; i < lg.graph.nodes.size(); ++i) {
      const CrfNode& cn = lg.graph.nodes[i];
      const NodeType& nt = model.node_type(cn.type);
      NodeRecord nr{};
      nr.type = cn.type;
      nr.label = lg.labels[i];
      nr.num_classes = nt.num_classes();
      nr.num_features = nt.num_effective_features();
      nr.class_weight =
          options_.class_weights.empty()
              ? 1.0
              : options_.class_weights[static_cast<std::size_t>(cn.type)][static_cast<std::size_t>(nr.label)];
      nr.feature_offset = static_cast<std::int64_t>(features_.size());
      features_.resize(features_.size() + static_cast<std::size_t>(nr.num_features));
      model.node_features(
          cn.type, cn.features, cn.confidence,
          std::span<double>(features_.data() + nr.feature_offset, static_cast<std::size_t>(nr.num_features)));
      nr.confidence_offset = -1;
      if (!cn.confidence.empty() &&
          (nt.unary_mode == UnaryMode::kConfidenceScaled || nt.unary_mode == UnaryMode::kConfidencePrior)) {
        nr.confidence_offset = static_cast<std::int64_t>(confidence_.size());
        for (double c : cn.confidence)
          confidence_.push_back(
              nt.unary_mode == UnaryMode::kConfidenceScaled ? c : std::log(std::max(c, nt.confidence_floor)));
      }
      nr.unary_offset = unary_size;
      unary_size += nr.num_classes;
      nodes_.push_back(nr);
    }
    std::int64_t pairwise_size = 0;
    const int base = graph_node_.back();
    for (const CrfEdge& ce : lg.graph.edges) {
      EdgeRecord er{};
      er.type = ce.type;
      er.first = ce.first;
      er.second = ce.second;
      er.num_features = model.edge_type(ce.type).num_effective_features();
      er.feature_offset = static_cast<std::int64_t>(features_.size());
      features_.resize(features_.size() + static_cast<std::size_t>(er.num_features));
      model.edge_features(
          ce.type, ce.features,
          std::span<double>(features_.data() + er.feature_offset, static_cast<std::size_t>(er.num_features)));
      er.pairwise_offset = pairwise_size;
      pairwise_size += static_cast<std::int64_t>(nodes_[static_cast<std::size_t>(base + ce.first)].num_classes) *
                       nodes_[static_cast<std::size_t>(base + ce.second)].num_classes;
      edges_.push_back(er);
    }
    graph_node_.push_back(static_cast<int>(nodes_.size()));
    graph_edge_.push_back(static_cast<int>(edges_.size()));
    graph_unary_size_.push_back(unary_size);
    graph_pairwise_size_.push_back(pairwise_size);
    groups_.push_back(lg.group);
  }
}

std::int64_t GraphObjective::unary_offset(int g, int i) const { return node(g, i).unary_offset; }
std::int64_t GraphObjective::pairwise_offset(int g, int k) const { return edge(g, k).pairwise_offset; }

std::string GraphObjective::graph_name(int g) const {
  return "training graph " + std::to_string(g) + " (group '" + groups_[static_cast<std::size_t>(g)] + "')";
}

void GraphObjective::compute_scores(int g, std::span<const double> w, const std::vector<std::vector<double>>& dense,
                                    GraphScores& scores) const {
  scores.unary.resize(static_cast<std::size_t>(graph_unary_size_[static_cast<std::size_t>(g)]));
  scores.pairwise.resize(static_cast<std::size_t>(graph_pairwise_size_[static_cast<std::size_t>(g)]));
  for (int i = 0; i < num_nodes(g); ++i) {
    const NodeRecord& nr = node(g, i);
    const double* x = features_.data() + nr.feature_offset;
    const double* wt = w.data() + node_offset_[static_cast<std::size_t>(nr.type)];
    double* s = scores.unary.data() + nr.unary_offset;
    const int nf = nr.num_features;
    for (int l = 0; l < nr.num_classes; ++l) {
      const double* wl = wt + l * nf;
      double acc = 0.0;
      for (int f = 0; f < nf; ++f) acc += wl[f] * x[f];
      s[l] = acc;
    }
    if (nr.confidence_offset >= 0) {
      const double* c = confidence_.data() + nr.confidence_offset;
      if (unary_mode_[static_cast<std::size_t>(nr.type)] == UnaryMode::kConfidenceScaled) {
        for (int l = 0; l < nr.num_classes; ++l) s[l] *= c[l];
      } else {
        for (int l = 0; l < nr.num_classes; ++l) s[l] += c[l];
      }
    }
  }
  for (int k = 0; k < num_edges(g); ++k) {
    const EdgeRecord& er = edge(g, k);
    const int cells = node(g, er.first).num_classes * node(g, er.second).num_classes;
    const double* x = features_.data() + er.feature_offset;
    const double* d = dense[static_cast<std::size_t>(er.type)].data();
    double* t = scores.pairwise.data() + er.pairwise_offset;
    const int nf = er.num_features;
    for (int c = 0; c < cells; ++c) {
      const double* row = d + static_cast<std::size_t>(c) * nf;
      double acc = 0.0;
      for (int f = 0; f < nf; ++f) acc += row[f] * x[f];
      t[c] = acc;
    }
  }
}

FactorGraph GraphObjective::factor_graph(int g, const GraphScores& scores, std::span<const double> unary_bonus) const {
  FactorGraph fg;
  const int n = num_nodes(g);
  for (int i = 0; i < n; ++i) fg.add_variable(node(g, i).num_classes);
  for (int i = 0; i < n; ++i) {
    const NodeRecord& nr = node(g, i);
    Eigen::ArrayXd u(nr.num_classes);
    for (int l = 0; l < nr.num_classes; ++l)
      u[l] = scores.unary[static_cast<std::size_t>(nr.unary_offset + l)] +
             (unary_bonus.empty() ? 0.0 : unary_bonus[static_cast<std::size_t>(nr.unary_offset + l)]);
    fg.add_unary(static_cast<VarIndex>(i), std::move(u));
  }
  for (int k = 0; k < num_edges(g); ++k) {
    const EdgeRecord& er = edge(g, k);
    const int cells = node(g, er.first).num_classes * node(g, er.second).num_classes;
    Eigen::ArrayXd table(cells);
    std::copy_n(scores.pairwise.data() + er.pairwise_offset, cells, table.data());
    fg.add_factor({static_cast<VarIndex>(er.first), static_cast<VarIndex>(er.second)}, std::move(table));
  }
  return fg;
}

FactorGraph GraphObjective::structure_graph(int g) const {
  GraphScores zero;
  zero.unary.assign(static_cast<std::size_t>(graph_unary_size_[static_cast<std::size_t>(g)]), 0.0);
  zero.pairwise.assign(static_cast<std::size_t>(graph_pairwise_size_[static_cast<std::size_t>(g)]), 0.0);
  return factor_graph(g, zero);
}

double GraphObjective::score(int g, const GraphScores& scores, std::span<const int> labels) const {
  double s = 0.0;
  for (int i = 0; i < num_nodes(g); ++i)
    s += scores.unary[static_cast<std::size_t>(node(g, i).unary_offset + labels[static_cast<std::size_t>(i)])];
  for (int k = 0; k < num_edges(g); ++k) {
    const EdgeRecord& er = edge(g, k);
    const int a = labels[static_cast<std::size_t>(er.first)];
    const int b = labels[static_cast<std::size_t>(er.second)];
    s += scores.pairwise[static_cast<std::size_t>(er.pairwise_offset + a + node(g, er.first).num_classes * b)];
  }
  return s;
}

double GraphObjective::truth_score(int g, const GraphScores& scores) const {
  double s = 0.0;
  for (int i = 0; i < num_nodes(g); ++i)
    s += scores.unary[static_cast<std::size_t>(node(g, i).unary_offset + node(g, i).label)];
  for (int k = 0; k < num_edges(g); ++k) {
    const EdgeRecord& er = edge(g, k);
    const int a = node(g, er.first).label;
    const int b = node(g, er.second).label;
    s += scores.pairwise[static_cast<std::size_t>(er.pairwise_offset + a + node(g, er.first).num_classes * b)];
  }
  return s;
}

void GraphObjective::add_features_minus_truth(int g, std::span<const int> labels, std::span<double> gradient) const {
  // Only nodes and edges whose labels differ from the truth contribute, so
  // equal parts cancel exactly rather than up to rounding.
  for (int i = 0; i < num_nodes(g); ++i) {
    const NodeRecord& nr = node(g, i);
    const int l = labels[static_cast<std::size_t>(i)];
    if (l == nr.label) continue;
    const double* x = features_.data() + nr.feature_offset;
    double cl = 1.0;
    double ct = 1.0;
    if (nr.confidence_offset >= 0 && unary_mode_[static_cast<std::size_t>(nr.type)] == UnaryMode::kConfidenceScaled) {
      cl = confidence_[static_cast<std::size_t>(nr.confidence_offset + l)];
      ct = confidence_[static_cast<std::size_t>(nr.confidence_offset + nr.label)];
    }
    double* gt = gradient.data() + node_offset_[static_cast<std::size_t>(nr.type)];
    double* gl = gt + l * nr.num_features;
    double* gy = gt + nr.label * nr.num_features;
    for (int f = 0; f < nr.num_features; ++f) {
      gl[f] += cl * x[f];
      gy[f] -= ct * x[f];
    }
  }
  for (int k = 0; k < num_edges(g); ++k) {
    const EdgeRecord& er = edge(g, k);
    const int k1 = node(g, er.first).num_classes;
    const int cell = labels[static_cast<std::size_t>(er.first)] + k1 * labels[static_cast<std::size_t>(er.second)];
    const int truth = node(g, er.first).label + k1 * node(g, er.second).label;
    if (cell == truth) continue;
    const double* x = features_.data() + er.feature_offset;
    double* gd = gradient.data() + dense_offset_[static_cast<std::size_t>(er.type)];
    double* row = gd + static_cast<std::int64_t>(cell) * er.num_features;
    double* rt = gd + static_cast<std::int64_t>(truth) * er.num_features;
    for (int f = 0; f < er.num_features; ++f) {
      row[f] += x[f];
      rt[f] -= x[f];
    }
  }
}

void GraphObjective::add_expected_minus_truth(int g, const MarginalResult& marginals,
                                              std::span<double> gradient) const {
  const int n = num_nodes(g);
  assert(static_cast<int>(marginals.variable_beliefs.size()) == n);
  assert(static_cast<int>(marginals.factor_beliefs.size()) == n + num_edges(g));
  std::vector<double> node_beliefs(static_cast<std::size_t>(graph_unary_size_[static_cast<std::size_t>(g)]));
  std::vector<double> edge_beliefs(static_cast<std::size_t>(graph_pairwise_size_[static_cast<std::size_t>(g)]));
  for (int i = 0; i < n; ++i) {
    const Eigen::ArrayXd& p = marginals.variable_beliefs[static_cast<std::size_t>(i)];
    std::copy_n(p.data(), p.size(), node_beliefs.data() + node(g, i).unary_offset);
  }
  for (int k = 0; k < num_edges(g); ++k) {
    const Eigen::ArrayXd& p = marginals.factor_beliefs[static_cast<std::size_t>(n + k)];
    std::copy_n(p.data(), p.size(), edge_beliefs.data() + edge(g, k).pairwise_offset);
  }
  add_expected_minus_truth(g, node_beliefs, edge_beliefs, gradient);
}

void GraphObjective::add_expected_minus_truth(int g, std::span<const double> node_beliefs,
                                              std::span<const double> edge_beliefs, std::span<double> gradient) const {
  const int n = num_nodes(g);
  assert(static_cast<std::int64_t>(node_beliefs.size()) == graph_unary_size_[static_cast<std::size_t>(g)]);
  assert(static_cast<std::int64_t>(edge_beliefs.size()) == graph_pairwise_size_[static_cast<std::size_t>(g)]);
  for (int i = 0; i < n; ++i) {
    const NodeRecord& nr = node(g, i);
    const double* p = node_beliefs.data() + nr.unary_offset;
    const double* x = features_.data() + nr.feature_offset;
    const bool scaled =
        nr.confidence_offset >= 0 && unary_mode_[static_cast<std::size_t>(nr.type)] == UnaryMode::kConfidenceScaled;
    const double* c = scaled ? confidence_.data() + nr.confidence_offset : nullptr;
    double* gt = gradient.data() + node_offset_[static_cast<std::size_t>(nr.type)];
    for (int l = 0; l < nr.num_classes; ++l) {
      double r = p[l] - (l == nr.label ? 1.0 : 0.0);
      if (scaled) r *= c[l];
      if (r == 0.0) continue;
      double* gl = gt + l * nr.num_features;
      for (int f = 0; f < nr.num_features; ++f) gl[f] += r * x[f];
    }
  }
  for (int k = 0; k < num_edges(g); ++k) {
    const EdgeRecord& er = edge(g, k);
    const double* p = edge_beliefs.data() + er.pairwise_offset;
    const int k1 = node(g, er.first).num_classes;
    const int cells = k1 * node(g, er.second).num_classes;
    const int truth = node(g, er.first).label + k1 * node(g, er.second).label;
    const double* x = features_.data() + er.feature_offset;
    double* gd = gradient.data() + dense_offset_[static_cast<std::size_t>(er.type)];
    const int nf = er.num_features;
    for (int c = 0; c < cells; ++c) {
      const double r = p[c] - (c == truth ? 1.0 : 0.0);
      if (r == 0.0) continue;
      double* row = gd + static_cast<std::int64_t>(c) * nf;
      for (int f = 0; f < nf; ++f) row[f] += r * x[f];
    }
  }
}

void GraphObjective::evaluate_block(int block, std::span<const double> w, const std::vector<std::vector<double>>& dense,
                                    std::span<double> out, bool with_gradient, GraphScores& scores) const {
  std::fill(out.begin(), out.end(), 0.0);
  const std::span<double> gradient = with_gradient ? out.first(gradient_size_) : std::span<double>{};
  double value = 0.0;
  const int g_begin = block * kBlockGraphs;
  const int g_end = std::min(num_graphs(), g_begin + kBlockGraphs);
  for (int g = g_begin; g < g_end; ++g) {
    compute_scores(g, w, dense, scores);
    value += graph_loss(g, scores, gradient);
  }
  out[out.size() - 1] = value;
}

double GraphObjective::evaluate(std::span<const double> w, std::span<double> gradient) const {
  if (static_cast<int>(w.size()) != num_parameters_)
    throw ModelError(name_ + ": " + std::to_string(num_parameters_) + " weights expected, got " +
                     std::to_string(w.size()));
  const bool with_gradient = !gradient.empty();
  if (with_gradient && static_cast<int>(gradient.size()) != num_parameters_)
    throw ModelError(name_ + ": gradient needs " + std::to_string(num_parameters_) + " entries");

  std::vector<std::vector<double>> dense(edge_index_.size());
  for (std::size_t e = 0; e < edge_index_.size(); ++e) {
    const std::vector<int>& idx = edge_index_[e];
    dense[e].resize(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) dense[e][k] = idx[k] < 0 ? 0.0 : w[static_cast<std::size_t>(idx[k])];
  }

  const int num_blocks = (num_graphs() + kBlockGraphs - 1) / kBlockGraphs;
  const std::size_t bsize = (with_gradient ? gradient_size_ : 0) + 1;
  std::vector<double> buffers(static_cast<std::size_t>(num_blocks) * bsize);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(num_blocks));
  std::atomic<int> next{0};
  auto work = [&]() {
    GraphScores scores;
    for (int b = next.fetch_add(1); b < num_blocks; b = next.fetch_add(1)) {
      try {
        evaluate_block(b, w, dense, std::span<double>(buffers.data() + static_cast<std::size_t>(b) * bsize, bsize),
                       with_gradient, scores);
      } catch (...) {
        errors[static_cast<std::size_t>(b)] = std::current_exception();
      }
    }
  };
  int threads = options_.num_threads > 0 ? options_.num_threads
                                         : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, num_blocks);
  if (threads <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads - 1));
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& th : pool) th.join();
  }
  // The first failing block in block order, whatever the thread count.
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);

  // Reduction in block order: independent of the thread count.
  const double inv_g = 1.0 / static_cast<double>(num_graphs());
  double value = 0.0;
  for (int b = 0; b < num_blocks; ++b) value += buffers[static_cast<std::size_t>(b) * bsize + bsize - 1];
  value *= inv_g;
  double sq_node = 0.0;
  double sq_edge = 0.0;
  for (int k = 0; k < num_parameters_; ++k) {
    const double x = w[static_cast<std::size_t>(k)];
    (k < num_node_parameters_ ? sq_node : sq_edge) += x * x;
  }
  value += 0.5 * options_.l2_node * sq_node + 0.5 * options_.l2_edge * sq_edge;
  if (!with_gradient) return value;

  std::vector<double> total(gradient_size_, 0.0);
  for (int b = 0; b < num_blocks; ++b) {
    const double* src = buffers.data() + static_cast<std::size_t>(b) * bsize;
    for (std::size_t k = 0; k < gradient_size_; ++k) total[k] += src[k];
  }
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (int k = 0; k < num_node_parameters_; ++k)
    gradient[static_cast<std::size_t>(k)] = total[static_cast<std::size_t>(k)];
  // Folding the dense tables through the tie map (CrfModel::fold_edge_gradient's rule).
  for (std::size_t e = 0; e < edge_index_.size(); ++e) {
    const std::vector<int>& idx = edge_index_[e];
    const double* d = total.data() + dense_offset_[e];
    for (std::size_t k = 0; k < idx.size(); ++k)
      if (idx[k] >= 0) gradient[static_cast<std::size_t>(idx[k])] += d[k];
  }
  for (int k = 0; k < num_parameters_; ++k) {
    const double x = w[static_cast<std::size_t>(k)];
    double& gk = gradient[static_cast<std::size_t>(k)];
    gk = gk * inv_g + (k < num_node_parameters_ ? options_.l2_node : options_.l2_edge) * x;
  }
  return value;
}

}  // namespace pgm::detail
