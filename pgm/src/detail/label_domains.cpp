#include "label_domains.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pgm::detail {

namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
}  // namespace

void LabelDomains::reset(const FactorGraph& graph) {
  init_domains(graph.cardinalities());
  std::vector<char>& allowed = table_;
  for (const Factor& f : graph.factors()) {
    const auto& t = f.log_table();
    if (f.arity() == 0 || !(t == kNegInf).any()) continue;
    if (f.arity() == 1) {
      for (Eigen::Index a = 0; a < t.size(); ++a) {
        if (t[a] == kNegInf) remove(f.scope()[0], static_cast<int>(a));
      }
      continue;
    }
    allowed.resize(f.size());
    for (Eigen::Index k = 0; k < t.size(); ++k) allowed[static_cast<std::size_t>(k)] = t[k] != kNegInf;
    add_constraint(f.scope().data(), f.arity(), allowed.data(), allowed.size());
  }
  finish();
}

void LabelDomains::reset(const PairwiseModel& model) {
  init_domains(model.cardinalities());
  for (int v = 0; v < model.num_variables(); ++v) {
    const auto u = model.unary(v);
    for (std::size_t a = 0; a < u.size(); ++a) {
      if (u[a] == kNegInf) remove(v, static_cast<int>(a));
    }
  }
  std::vector<char>& allowed = table_;
  for (const PairwiseModel::Edge& e : model.edges()) {
    const auto size =
        static_cast<std::size_t>(model.cardinality(e.i)) * static_cast<std::size_t>(model.cardinality(e.j));
    const double* t = model.pairwise().data() + e.offset;
    if (std::none_of(t, t + size, [](double x) { return x == kNegInf; })) continue;
    allowed.resize(size);
    for (std::size_t k = 0; k < size; ++k) allowed[k] = t[k] != kNegInf;
    const VarIndex scope[2] = {e.i, e.j};
    add_constraint(scope, 2, allowed.data(), allowed.size());
  }
  finish();
}

void LabelDomains::init_domains(const std::vector<int>& cardinalities) {
  card_ = cardinalities;
  const std::size_t n = card_.size();
  offset_.assign(n + 1, 0);
  for (std::size_t v = 0; v < n; ++v) offset_[v + 1] = offset_[v] + card_[v];
  domain_.assign(static_cast<std::size_t>(offset_[n]), 1);
  size_ = card_;
  constraints_.clear();
  scope_.clear();
  allowed_.clear();
  trail_.clear();
  queue_.clear();
}

void LabelDomains::add_constraint(const VarIndex* scope, int arity, const char* allowed, std::size_t size) {
  constraints_.push_back({static_cast<std::int64_t>(scope_.size()), arity, static_cast<std::int64_t>(allowed_.size()),
                          static_cast<std::int64_t>(size)});
  scope_.insert(scope_.end(), scope, scope + arity);
  allowed_.insert(allowed_.end(), allowed, allowed + size);
}

void LabelDomains::finish() {
  const std::size_t n = card_.size();
  adj_offset_.assign(n + 1, 0);
  for (const Constraint& c : constraints_) {
    for (int q = 0; q < c.arity; ++q)
      ++adj_offset_[static_cast<std::size_t>(scope_[static_cast<std::size_t>(c.scope + q)]) + 1];
  }
  for (std::size_t v = 0; v < n; ++v) adj_offset_[v + 1] += adj_offset_[v];
  adj_.assign(static_cast<std::size_t>(adj_offset_[n]), 0);
  std::vector<std::int64_t>& fill = fill_;
  fill.assign(adj_offset_.begin(), adj_offset_.end() - 1);
  int max_arity = 0;
  for (std::size_t c = 0; c < constraints_.size(); ++c) {
    const Constraint& k = constraints_[c];
    max_arity = std::max(max_arity, k.arity);
    for (int q = 0; q < k.arity; ++q) {
      const auto v = static_cast<std::size_t>(scope_[static_cast<std::size_t>(k.scope + q)]);
      adj_[static_cast<std::size_t>(fill[v]++)] = static_cast<int>(c);
    }
  }
  queued_.assign(constraints_.size(), 0);
  labels_.assign(static_cast<std::size_t>(max_arity), 0);
  const int kmax = card_.empty() ? 1 : *std::max_element(card_.begin(), card_.end());
  supported_.assign(static_cast<std::size_t>(max_arity) * static_cast<std::size_t>(std::max(1, kmax)), 0);
  // The removals of zero unaries are the starting state, not undoable.
  trail_.clear();
}

bool LabelDomains::remove(VarIndex v, int a) {
  const auto slot = offset_[static_cast<std::size_t>(v)] + a;
  if (!domain_[static_cast<std::size_t>(slot)]) return size_[static_cast<std::size_t>(v)] > 0;
  domain_[static_cast<std::size_t>(slot)] = 0;
  trail_.push_back(slot);
  return --size_[static_cast<std::size_t>(v)] > 0;
}

void LabelDomains::undo(std::size_t mark) {
  while (trail_.size() > mark) {
    const std::int64_t slot = trail_.back();
    trail_.pop_back();
    domain_[static_cast<std::size_t>(slot)] = 1;
    const auto it = std::upper_bound(offset_.begin(), offset_.end(), slot);
    ++size_[static_cast<std::size_t>(it - offset_.begin() - 1)];
  }
}

bool LabelDomains::revise(int ci) {
  const Constraint& c = constraints_[static_cast<std::size_t>(ci)];
  const VarIndex* scope = scope_.data() + c.scope;
  const char* table = allowed_.data() + c.table;
  const int kmax = static_cast<int>(supported_.size()) / std::max<int>(1, static_cast<int>(labels_.size()));
  std::fill(supported_.begin(), supported_.end(), 0);
  std::fill_n(labels_.begin(), c.arity, 0);
  for (std::int64_t idx = 0; idx < c.size; ++idx) {
    if (table[idx]) {
      bool possible = true;
      for (int q = 0; q < c.arity && possible; ++q) possible = allowed(scope[q], labels_[static_cast<std::size_t>(q)]);
      if (possible) {
        for (int q = 0; q < c.arity; ++q)
          supported_[static_cast<std::size_t>(q * kmax + labels_[static_cast<std::size_t>(q)])] = 1;
      }
    }
    for (int q = 0; q < c.arity; ++q) {
      if (++labels_[static_cast<std::size_t>(q)] < card_[static_cast<std::size_t>(scope[q])]) break;
      labels_[static_cast<std::size_t>(q)] = 0;
    }
  }
  for (int q = 0; q < c.arity; ++q) {
    const VarIndex v = scope[q];
    bool changed = false;
    for (int a = 0; a < card_[static_cast<std::size_t>(v)]; ++a) {
      if (allowed(v, a) && !supported_[static_cast<std::size_t>(q * kmax + a)]) {
        if (!remove(v, a)) return false;
        changed = true;
      }
    }
    if (!changed) continue;
    for (auto k = adj_offset_[static_cast<std::size_t>(v)]; k < adj_offset_[static_cast<std::size_t>(v) + 1]; ++k) {
      const int other = adj_[static_cast<std::size_t>(k)];
      if (other != ci && !queued_[static_cast<std::size_t>(other)]) {
        queued_[static_cast<std::size_t>(other)] = 1;
        queue_.push_back(other);
      }
    }
  }
  return true;
}

bool LabelDomains::run_queue() {
  bool ok = true;
  for (std::size_t h = 0; h < queue_.size() && ok; ++h) {
    const int c = queue_[h];
    queued_[static_cast<std::size_t>(c)] = 0;
    ok = revise(c);
  }
  for (int c : queue_) queued_[static_cast<std::size_t>(c)] = 0;
  queue_.clear();
  return ok;
}

bool LabelDomains::propagate_all() {
  for (std::size_t v = 0; v < card_.size(); ++v) {
    if (size_[v] == 0) return false;
  }
  for (std::size_t c = 0; c < constraints_.size(); ++c) {
    queued_[c] = 1;
    queue_.push_back(static_cast<int>(c));
  }
  return run_queue();
}

bool LabelDomains::assign(VarIndex v, int a) {
  for (int b = 0; b < card_[static_cast<std::size_t>(v)]; ++b) {
    if (b != a && allowed(v, b)) remove(v, b);
  }
  if (!allowed(v, a)) return false;
  for (auto k = adj_offset_[static_cast<std::size_t>(v)]; k < adj_offset_[static_cast<std::size_t>(v) + 1]; ++k) {
    const int c = adj_[static_cast<std::size_t>(k)];
    if (!queued_[static_cast<std::size_t>(c)]) {
      queued_[static_cast<std::size_t>(c)] = 1;
      queue_.push_back(c);
    }
  }
  return run_queue();
}

}  // namespace pgm::detail
