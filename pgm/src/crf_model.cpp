#include "pgm/crf_model.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "pgm/enum_names.hpp"

namespace pgm {

std::string EdgeType::feature_name(int f) const {
  if (f < static_cast<int>(features.size())) return features[static_cast<std::size_t>(f)];
  return "bias";
}

std::string NodeType::feature_name(int f) const {
  const int nf = static_cast<int>(features.size());
  if (f < nf) return features[static_cast<std::size_t>(f)];
  if (bias && f == nf) return "bias";
  const int l = f - nf - (bias ? 1 : 0);
  return "log_confidence:" + (l >= 0 && l < num_classes() ? classes[static_cast<std::size_t>(l)] : std::string("?"));
}

WeightTie EdgeType::tie(int f) const {
  if (ties.empty()) return {};
  return ties[static_cast<std::size_t>(f)];
}

CrfModel::CrfModel(std::vector<NodeType> node_types, std::vector<EdgeType> edge_types)
    : node_types_(std::move(node_types)), edge_types_(std::move(edge_types)) {
  for (std::size_t t = 0; t < node_types_.size(); ++t) {
    const NodeType& nt = node_types_[t];
    const std::string where = "node type " + std::to_string(t) + " '" + nt.name + "'";
    if (nt.classes.empty()) throw ModelError(where + ": needs at least one class");
    if (!(nt.confidence_floor > 0.0 && nt.confidence_floor <= 1.0))
      throw ModelError(where + ": confidence_floor must be in (0, 1], got " + std::to_string(nt.confidence_floor));
  }
  const int nnt = num_node_types();
  for (std::size_t e = 0; e < edge_types_.size(); ++e) {
    const EdgeType& et = edge_types_[e];
    const std::string where = "edge type " + std::to_string(e) + " '" + et.name + "'";
    if (et.first < 0 || et.first >= nnt || et.second < 0 || et.second >= nnt)
      throw ModelError(where + ": endpoint node type out of range (there are " + std::to_string(nnt) + " node types)");
    const int nf = et.num_effective_features();
    if (!et.ties.empty() && static_cast<int>(et.ties.size()) != nf)
      throw ModelError(where + ": " + std::to_string(et.ties.size()) + " ties given for " + std::to_string(nf) +
                       " effective features");
    const int k1 = node_types_[static_cast<std::size_t>(et.first)].num_classes();
    const int k2 = node_types_[static_cast<std::size_t>(et.second)].num_classes();
    for (int f = 0; f < nf; ++f) {
      const WeightTie tie = et.tie(f);
      const std::string fw = where + ", feature '" + et.feature_name(f) + "'";
      if (tie.kind != TieKind::kFull && k1 != k2)
        throw ModelError(fw + ": a " + to_string(tie.kind) + " tie needs the same number of classes at both ends (" +
                         std::to_string(k1) + " vs " + std::to_string(k2) + ")");
      if (tie.kind == TieKind::kTranspose) {
        if (tie.source < 0 || tie.source >= nf || tie.source == f)
          throw ModelError(fw +
                           ": transpose tie needs another feature of the same edge type as "
                           "its source");
        if (et.tie(tie.source).kind == TieKind::kTranspose)
          throw ModelError(fw + ": the source of a transpose tie must not itself be a transpose");
      }
    }
  }
  node_std_.resize(node_types_.size());
  edge_std_.resize(edge_types_.size());
  build_layout();
}

void CrfModel::build_layout() {
  int off = 0;
  node_offset_.clear();
  for (const NodeType& nt : node_types_) {
    node_offset_.push_back(off);
    off += nt.num_classes() * nt.num_effective_features();
  }
  edge_offset_.clear();
  edge_index_.clear();
  for (const EdgeType& et : edge_types_) {
    edge_offset_.push_back(off);
    const int k1 = node_types_[static_cast<std::size_t>(et.first)].num_classes();
    const int k2 = node_types_[static_cast<std::size_t>(et.second)].num_classes();
    const int nf = et.num_effective_features();
    std::vector<int> index(static_cast<std::size_t>(k1) * k2 * nf, -1);
    auto at = [&](int a, int b, int f) -> int& {
      return index[(static_cast<std::size_t>(a) + static_cast<std::size_t>(k1) * b) * nf + f];
    };
    for (int f = 0; f < nf; ++f) {
      switch (et.tie(f).kind) {
        case TieKind::kFull:
          for (int a = 0; a < k1; ++a)
            for (int b = 0; b < k2; ++b) at(a, b, f) = off++;
          break;
        case TieKind::kSymmetric:
          for (int a = 0; a < k1; ++a)
            for (int b = a; b < k2; ++b) at(a, b, f) = at(b, a, f) = off++;
          break;
        case TieKind::kDiagonal:
          for (int a = 0; a < k1; ++a) at(a, a, f) = off++;
          break;
        case TieKind::kPotts:
          for (int a = 0; a < k1; ++a) at(a, a, f) = off;
          ++off;
          break;
        case TieKind::kTranspose: break;
      }
    }
    for (int f = 0; f < nf; ++f) {
      const WeightTie tie = et.tie(f);
      if (tie.kind != TieKind::kTranspose) continue;
      for (int a = 0; a < k1; ++a)
        for (int b = 0; b < k2; ++b) at(a, b, f) = at(b, a, tie.source);
    }
    edge_index_.push_back(std::move(index));
  }
  parameters_.assign(static_cast<std::size_t>(off), 0.0);
}

int CrfModel::find_node_type(const std::string& name) const {
  for (int t = 0; t < num_node_types(); ++t)
    if (node_type(t).name == name) return t;
  return -1;
}

int CrfModel::find_edge_type(const std::string& name) const {
  for (int e = 0; e < num_edge_types(); ++e)
    if (edge_type(e).name == name) return e;
  return -1;
}

void CrfModel::set_parameters(std::span<const double> w) {
  if (w.size() != parameters_.size())
    throw ModelError("CRF model has " + std::to_string(parameters_.size()) + " weights, got " +
                     std::to_string(w.size()));
  for (std::size_t k = 0; k < w.size(); ++k)
    if (!std::isfinite(w[k])) throw ModelError("CRF weight " + std::to_string(k) + " is not finite");
  std::copy(w.begin(), w.end(), parameters_.begin());
}

Eigen::MatrixXd CrfModel::unary_weights(int t) const {
  const NodeType& nt = node_type(t);
  const int k = nt.num_classes();
  const int nf = nt.num_effective_features();
  Eigen::MatrixXd m(k, nf);
  const double* w = parameters_.data() + node_offset(t);
  for (int l = 0; l < k; ++l)
    for (int f = 0; f < nf; ++f) m(l, f) = w[l * nf + f];
  return m;
}

Eigen::MatrixXd CrfModel::pairwise_weights(int e, int f) const {
  const EdgeType& et = edge_type(e);
  const int k1 = node_type(et.first).num_classes();
  const int k2 = node_type(et.second).num_classes();
  const int nf = et.num_effective_features();
  const auto idx = edge_parameter_index(e);
  Eigen::MatrixXd m(k1, k2);
  for (int a = 0; a < k1; ++a)
    for (int b = 0; b < k2; ++b) {
      const int p = idx[(static_cast<std::size_t>(a) + static_cast<std::size_t>(k1) * b) * nf + f];
      m(a, b) = p < 0 ? 0.0 : parameters_[static_cast<std::size_t>(p)];
    }
  return m;
}

void CrfModel::expand_edge_weights(int e, std::span<const double> w, std::span<double> dense) const {
  const auto idx = edge_parameter_index(e);
  assert(dense.size() == idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) dense[k] = idx[k] < 0 ? 0.0 : w[static_cast<std::size_t>(idx[k])];
}

void CrfModel::fold_edge_gradient(int e, std::span<const double> dense, std::span<double> grad) const {
  const auto idx = edge_parameter_index(e);
  assert(dense.size() == idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k)
    if (idx[k] >= 0) grad[static_cast<std::size_t>(idx[k])] += dense[k];
}

namespace {

void check_standardization(const Standardization& s, std::size_t nf, const std::string& where) {
  if (s.empty() && s.scale.empty()) return;
  if (s.mean.size() != nf || s.scale.size() != nf)
    throw ModelError(where + ": standardisation needs " + std::to_string(nf) + " means and scales, got " +
                     std::to_string(s.mean.size()) + " and " + std::to_string(s.scale.size()));
  for (std::size_t f = 0; f < nf; ++f) {
    if (!std::isfinite(s.mean[f]))
      throw ModelError(where + ": standardisation mean of feature " + std::to_string(f) + " is not finite");
    if (!(std::isfinite(s.scale[f]) && s.scale[f] > 0.0))
      throw ModelError(where + ": standardisation scale of feature " + std::to_string(f) +
                       " must be positive and finite");
  }
}

}  // namespace

void CrfModel::set_node_standardization(int t, Standardization s) {
  check_standardization(s, node_type(t).features.size(), "node type '" + node_type(t).name + "'");
  node_std_[static_cast<std::size_t>(t)] = std::move(s);
}

void CrfModel::set_edge_standardization(int e, Standardization s) {
  check_standardization(s, edge_type(e).features.size(), "edge type '" + edge_type(e).name + "'");
  edge_std_[static_cast<std::size_t>(e)] = std::move(s);
}

void CrfModel::node_features(int t, std::span<const double> raw, std::span<const double> confidence,
                             std::span<double> out) const {
  const NodeType& nt = node_type(t);
  const Standardization& s = node_standardization(t);
  const std::size_t nf = nt.features.size();
  assert(raw.size() == nf && out.size() == static_cast<std::size_t>(nt.num_effective_features()));
  for (std::size_t f = 0; f < nf; ++f) out[f] = s.apply(f, raw[f]);
  if (nt.bias) out[nf] = 1.0;
  if (nt.unary_mode == UnaryMode::kConfidenceFeatures) {
    const std::size_t first = nf + (nt.bias ? 1 : 0);
    const std::size_t k = static_cast<std::size_t>(nt.num_classes());
    assert(confidence.empty() || confidence.size() == k);
    for (std::size_t l = 0; l < k; ++l) {
      out[first + l] = confidence.empty() ? 0.0 : std::log(std::max(confidence[l], nt.confidence_floor));
    }
  }
}

void CrfModel::edge_features(int e, std::span<const double> raw, std::span<double> out) const {
  const EdgeType& et = edge_type(e);
  const Standardization& s = edge_standardization(e);
  const std::size_t nf = et.features.size();
  assert(raw.size() == nf && out.size() == static_cast<std::size_t>(et.num_effective_features()));
  for (std::size_t f = 0; f < nf; ++f) out[f] = s.apply(f, raw[f]);
  if (et.bias) out[nf] = 1.0;
}

void CrfModel::unary_scores(int t, std::span<const double> x, std::span<const double> confidence,
                            std::span<double> out) const {
  const NodeType& nt = node_type(t);
  const int k = nt.num_classes();
  const int nf = nt.num_effective_features();
  const double* w = parameters_.data() + node_offset(t);
  for (int l = 0; l < k; ++l) {
    double s = 0.0;
    for (int f = 0; f < nf; ++f) s += w[l * nf + f] * x[static_cast<std::size_t>(f)];
    if (!confidence.empty()) {
      const double c = confidence[static_cast<std::size_t>(l)];
      if (nt.unary_mode == UnaryMode::kConfidenceScaled)
        s *= c;
      else if (nt.unary_mode == UnaryMode::kConfidencePrior)
        s += std::log(std::max(c, nt.confidence_floor));
    }
    out[static_cast<std::size_t>(l)] = s;
  }
}

namespace {

bool same_types(const EdgeType& a, const EdgeType& b) {
  if (!(a.name == b.name && a.first == b.first && a.second == b.second && a.features == b.features && a.bias == b.bias))
    return false;
  for (int f = 0; f < a.num_effective_features(); ++f) {
    const WeightTie ta = a.tie(f);
    const WeightTie tb = b.tie(f);
    if (ta.kind != tb.kind || (ta.kind == TieKind::kTranspose && ta.source != tb.source)) return false;
  }
  return true;
}

}  // namespace

bool CrfModel::operator==(const CrfModel& o) const {
  if (num_node_types() != o.num_node_types() || num_edge_types() != o.num_edge_types()) return false;
  for (int t = 0; t < num_node_types(); ++t)
    if (node_type(t) != o.node_type(t)) return false;
  for (int e = 0; e < num_edge_types(); ++e)
    if (!same_types(edge_type(e), o.edge_type(e))) return false;
  return parameters_ == o.parameters_ && node_std_ == o.node_std_ && edge_std_ == o.edge_std_;
}

namespace {

constexpr EnumName<UnaryMode> kUnaryModeNames[] = {{UnaryMode::kLinear, "linear"},
                                                   {UnaryMode::kConfidenceScaled, "confidence_scaled"},
                                                   {UnaryMode::kConfidencePrior, "confidence_prior"},
                                                   {UnaryMode::kConfidenceFeatures, "confidence_features"}};

constexpr EnumName<TieKind> kTieKindNames[] = {{TieKind::kFull, "full"},
                                               {TieKind::kSymmetric, "symmetric"},
                                               {TieKind::kTranspose, "transpose"},
                                               {TieKind::kDiagonal, "diagonal"},
                                               {TieKind::kPotts, "potts"}};

}  // namespace

std::string to_string(UnaryMode m) { return std::string(name_of(kUnaryModeNames, m)); }

UnaryMode parse_unary_mode(const std::string& name) {
  return parse_name<ModelError>(kUnaryModeNames, name, "unary mode");
}

std::vector<std::string_view> unary_mode_names() { return names_of(kUnaryModeNames); }

std::string to_string(TieKind k) { return std::string(name_of(kTieKindNames, k)); }

TieKind parse_tie_kind(const std::string& name) { return parse_name<ModelError>(kTieKindNames, name, "weight tie"); }

}  // namespace pgm
