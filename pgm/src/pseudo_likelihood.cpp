#include "pgm/pseudo_likelihood.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

namespace pgm {

namespace {

// Graphs per work unit. Fixed (not derived from the thread count) so that the
// order of the floating-point reduction, and hence the result, is the same
// for any number of threads.
constexpr int kBlockGraphs = 16;

}  // namespace

PseudoLikelihood::PseudoLikelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                   PseudoLikelihoodOptions options)
    : options_(std::move(options)) {
  options_.validate();
  if (graphs.empty()) throw ModelError("pseudo-likelihood: the training set has no graphs");
  if (!options_.class_weights.empty()) {
    if (static_cast<int>(options_.class_weights.size()) != model.num_node_types())
      throw OptionsError("PseudoLikelihoodOptions.class_weights: one vector per node type expected (" +
                         std::to_string(model.num_node_types()) + "), got " +
                         std::to_string(options_.class_weights.size()));
    for (int t = 0; t < model.num_node_types(); ++t)
      if (static_cast<int>(options_.class_weights[static_cast<std::size_t>(t)].size()) !=
          model.node_type(t).num_classes())
        throw OptionsError("PseudoLikelihoodOptions.class_weights[" + std::to_string(t) +
                           "]: one weight per class of node type '" + model.node_type(t).name + "' expected");
  }
  num_parameters_ = model.num_parameters();
  num_node_parameters_ = model.num_node_parameters();
  for (int t = 0; t < model.num_node_types(); ++t) {
    const NodeType& nt = model.node_type(t);
    unary_mode_.push_back(nt.unary_mode);
    confidence_floor_.push_back(nt.confidence_floor);
    node_offset_.push_back(model.node_offset(t));
    max_classes_ = std::max(max_classes_, nt.num_classes());
  }
  block_buffer_size_ = static_cast<std::size_t>(num_node_parameters_);
  for (int e = 0; e < model.num_edge_types(); ++e) {
    const auto idx = model.edge_parameter_index(e);
    edge_index_.emplace_back(idx.begin(), idx.end());
    dense_offset_.push_back(static_cast<std::int64_t>(block_buffer_size_));
    block_buffer_size_ += idx.size();
  }
  block_buffer_size_ += 1;  // the value

  graph_node_.push_back(0);
  graph_edge_.push_back(0);
  std::vector<std::vector<Incidence>> local_incidence;
  for (std::size_t gi = 0; gi < graphs.size(); ++gi) {
    const LabelledCrfGraph& lg = graphs[gi];
    try {
      validate(model, lg);
    } catch (const ModelError& err) {
      throw ModelError("training graph " + std::to_string(gi) + " (group '" + lg.group + "'): " + err.what());
    }
    const int base = static_cast<int>(nodes_.size());
    const int n = static_cast<int>(lg.graph.nodes.size());
    max_nodes_ = std::max(max_nodes_, n);
    local_incidence.assign(static_cast<std::size_t>(n), {});
    for (std::size_t k = 0; k < lg.graph.edges.size(); ++k) {
      const CrfEdge& ce = lg.graph.edges[k];
      const int eidx = static_cast<int>(edges_.size());
      EdgeRecord er{ce.type, base + ce.first, base + ce.second, model.edge_type(ce.type).num_effective_features(),
                    static_cast<std::int64_t>(features_.size())};
      features_.resize(features_.size() + static_cast<std::size_t>(er.num_features));
      model.edge_features(
          ce.type, ce.features,
          std::span<double>(features_.data() + er.feature_offset, static_cast<std::size_t>(er.num_features)));
      edges_.push_back(er);
      local_incidence[static_cast<std::size_t>(ce.first)].push_back({eidx, true});
      local_incidence[static_cast<std::size_t>(ce.second)].push_back({eidx, false});
    }
    for (int i = 0; i < n; ++i) {
      const CrfNode& cn = lg.graph.nodes[static_cast<std::size_t>(i)];
      const NodeType& nt = model.node_type(cn.type);
      NodeRecord nr{};
      nr.type = cn.type;
      nr.label = lg.labels[static_cast<std::size_t>(i)];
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
      nr.incidence_begin = static_cast<std::int64_t>(incidence_.size());
      for (const Incidence& inc : local_incidence[static_cast<std::size_t>(i)]) incidence_.push_back(inc);
      nr.incidence_end = static_cast<std::int64_t>(incidence_.size());
      nodes_.push_back(nr);
    }
    graph_node_.push_back(static_cast<int>(nodes_.size()));
    graph_edge_.push_back(static_cast<int>(edges_.size()));
  }
}

void PseudoLikelihood::evaluate_block(int block, std::span<const double> w,
                                      const std::vector<std::vector<double>>& dense, std::span<double> out,
                                      bool with_gradient, std::vector<double>& scratch) const {
  std::fill(out.begin(), out.end(), 0.0);
  const int kmax = max_classes_;
  scratch.resize(static_cast<std::size_t>(2 * max_nodes_ * kmax));
  double* score = scratch.data();
  double* resid = scratch.data() + static_cast<std::size_t>(max_nodes_) * kmax;
  double value = 0.0;
  const int g_begin = block * kBlockGraphs;
  const int g_end = std::min(num_graphs(), g_begin + kBlockGraphs);
  for (int g = g_begin; g < g_end; ++g) {
    const int n0 = graph_node_[static_cast<std::size_t>(g)];
    const int n1 = graph_node_[static_cast<std::size_t>(g) + 1];
    // Unary scores.
    for (int i = n0; i < n1; ++i) {
      const NodeRecord& nr = nodes_[static_cast<std::size_t>(i)];
      const double* x = features_.data() + nr.feature_offset;
      const double* wt = w.data() + node_offset_[static_cast<std::size_t>(nr.type)];
      double* s = score + static_cast<std::size_t>(i - n0) * kmax;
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
    // Pairwise contributions with the neighbour at its true label.
    const int e0 = graph_edge_[static_cast<std::size_t>(g)];
    const int e1 = graph_edge_[static_cast<std::size_t>(g) + 1];
    for (int e = e0; e < e1; ++e) {
      const EdgeRecord& er = edges_[static_cast<std::size_t>(e)];
      const NodeRecord& ni = nodes_[static_cast<std::size_t>(er.first)];
      const NodeRecord& nj = nodes_[static_cast<std::size_t>(er.second)];
      const double* x = features_.data() + er.feature_offset;
      const double* d = dense[static_cast<std::size_t>(er.type)].data();
      const int k1 = ni.num_classes;
      const int nf = er.num_features;
      double* si = score + static_cast<std::size_t>(er.first - n0) * kmax;
      double* sj = score + static_cast<std::size_t>(er.second - n0) * kmax;
      // Node i varies over a with j at its label: entries (a, y_j).
      const double* col = d + static_cast<std::size_t>(k1) * nj.label * nf;
      for (int a = 0; a < k1; ++a) {
        const double* row = col + a * nf;
        double acc = 0.0;
        for (int f = 0; f < nf; ++f) acc += row[f] * x[f];
        si[a] += acc;
      }
      // Node j varies over b with i at its label: entries (y_i, b).
      for (int b = 0; b < nj.num_classes; ++b) {
        const double* row = d + (static_cast<std::size_t>(ni.label) + static_cast<std::size_t>(k1) * b) * nf;
        double acc = 0.0;
        for (int f = 0; f < nf; ++f) acc += row[f] * x[f];
        sj[b] += acc;
      }
    }
    // Local conditionals.
    for (int i = n0; i < n1; ++i) {
      const NodeRecord& nr = nodes_[static_cast<std::size_t>(i)];
      double* s = score + static_cast<std::size_t>(i - n0) * kmax;
      double* r = resid + static_cast<std::size_t>(i - n0) * kmax;
      double mx = -std::numeric_limits<double>::infinity();
      for (int l = 0; l < nr.num_classes; ++l) mx = std::max(mx, s[l]);
      double z = 0.0;
      for (int l = 0; l < nr.num_classes; ++l) {
        r[l] = std::exp(s[l] - mx);
        z += r[l];
      }
      const double lse = mx + std::log(z);
      value += nr.class_weight * (lse - s[nr.label]);
      if (with_gradient) {
        const double inv = nr.class_weight / z;
        for (int l = 0; l < nr.num_classes; ++l) r[l] *= inv;
        r[nr.label] -= nr.class_weight;
      }
    }
    if (!with_gradient) continue;
    // Unary gradient.
    for (int i = n0; i < n1; ++i) {
      const NodeRecord& nr = nodes_[static_cast<std::size_t>(i)];
      const double* x = features_.data() + nr.feature_offset;
      double* gt = out.data() + node_offset_[static_cast<std::size_t>(nr.type)];
      const double* r = resid + static_cast<std::size_t>(i - n0) * kmax;
      const int nf = nr.num_features;
      const bool scaled =
          nr.confidence_offset >= 0 && unary_mode_[static_cast<std::size_t>(nr.type)] == UnaryMode::kConfidenceScaled;
      const double* c = scaled ? confidence_.data() + nr.confidence_offset : nullptr;
      for (int l = 0; l < nr.num_classes; ++l) {
        const double coef = scaled ? r[l] * c[l] : r[l];
        double* gl = gt + l * nf;
        for (int f = 0; f < nf; ++f) gl[f] += coef * x[f];
      }
    }
    // Pairwise gradient into the dense tables.
    for (int e = e0; e < e1; ++e) {
      const EdgeRecord& er = edges_[static_cast<std::size_t>(e)];
      const NodeRecord& ni = nodes_[static_cast<std::size_t>(er.first)];
      const NodeRecord& nj = nodes_[static_cast<std::size_t>(er.second)];
      const double* x = features_.data() + er.feature_offset;
      double* gd = out.data() + dense_offset_[static_cast<std::size_t>(er.type)];
      const int k1 = ni.num_classes;
      const int nf = er.num_features;
      const double* ri = resid + static_cast<std::size_t>(er.first - n0) * kmax;
      const double* rj = resid + static_cast<std::size_t>(er.second - n0) * kmax;
      double* col = gd + static_cast<std::size_t>(k1) * nj.label * nf;
      for (int a = 0; a < k1; ++a) {
        double* row = col + a * nf;
        const double ra = ri[a];
        for (int f = 0; f < nf; ++f) row[f] += ra * x[f];
      }
      for (int b = 0; b < nj.num_classes; ++b) {
        double* row = gd + (static_cast<std::size_t>(ni.label) + static_cast<std::size_t>(k1) * b) * nf;
        const double rb = rj[b];
        for (int f = 0; f < nf; ++f) row[f] += rb * x[f];
      }
    }
  }
  out[out.size() - 1] = value;
}

double PseudoLikelihood::evaluate(std::span<const double> w, std::span<double> gradient) const {
  if (static_cast<int>(w.size()) != num_parameters_)
    throw ModelError("pseudo-likelihood: " + std::to_string(num_parameters_) + " weights expected, got " +
                     std::to_string(w.size()));
  const bool with_gradient = !gradient.empty();
  if (with_gradient && static_cast<int>(gradient.size()) != num_parameters_)
    throw ModelError("pseudo-likelihood: gradient needs " + std::to_string(num_parameters_) + " entries");

  std::vector<std::vector<double>> dense(edge_index_.size());
  for (std::size_t e = 0; e < edge_index_.size(); ++e) {
    const std::vector<int>& idx = edge_index_[e];
    dense[e].resize(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) dense[e][k] = idx[k] < 0 ? 0.0 : w[static_cast<std::size_t>(idx[k])];
  }

  const int num_blocks = (num_graphs() + kBlockGraphs - 1) / kBlockGraphs;
  const std::size_t bsize = with_gradient ? block_buffer_size_ : 1;
  std::vector<double> buffers(static_cast<std::size_t>(num_blocks) * bsize);
  std::atomic<int> next{0};
  auto work = [&]() {
    std::vector<double> scratch;
    for (int b = next.fetch_add(1); b < num_blocks; b = next.fetch_add(1))
      evaluate_block(b, w, dense, std::span<double>(buffers.data() + static_cast<std::size_t>(b) * bsize, bsize),
                     with_gradient, scratch);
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

  std::vector<double> total(block_buffer_size_, 0.0);
  for (int b = 0; b < num_blocks; ++b) {
    const double* src = buffers.data() + static_cast<std::size_t>(b) * bsize;
    for (std::size_t k = 0; k + 1 < bsize; ++k) total[k] += src[k];
  }
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (int k = 0; k < num_node_parameters_; ++k)
    gradient[static_cast<std::size_t>(k)] = total[static_cast<std::size_t>(k)];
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

}  // namespace pgm
