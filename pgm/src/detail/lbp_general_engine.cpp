#include "lbp_general_engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "label_domains.hpp"
#include "lbp_run_control.hpp"
#include "residual_heap.hpp"

namespace pgm::detail {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Log of sum of exp over [a, a + n); -inf for an empty or all -inf range.
double log_sum_exp(const double* a, int n) {
  double mx = kNegInf;
  for (int k = 0; k < n; ++k) mx = std::max(mx, a[k]);
  if (mx == kNegInf) return kNegInf;
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += std::exp(a[k] - mx);
  return mx + std::log(s);
}

// log((1 - d) e^a + d e^b) without overflow; -inf when both are -inf.
double log_mix(double a, double b, double d) {
  const double mx = std::max(a, b);
  if (mx == kNegInf) return kNegInf;
  return mx + std::log((1.0 - d) * std::exp(a - mx) + d * std::exp(b - mx));
}

// Any factor graph, log domain. Messages are factor-to-variable, one per
// (factor, scope position) "slot"; variable-to-factor messages are cavities
// of the variable sums lb.

class GeneralEngine {
 public:
  GeneralEngine(const FactorGraph& g, bool max_product, double damping) : g_(g), max_(max_product), damping_(damping) {
    const int n = g.num_variables();
    voff_.resize(static_cast<std::size_t>(n) + 1, 0);
    for (int v = 0; v < n; ++v)
      voff_[static_cast<std::size_t>(v) + 1] = voff_[static_cast<std::size_t>(v)] + g.cardinality(v);
    lb_.assign(static_cast<std::size_t>(voff_.back()), 0.0);
    sbase_.resize(static_cast<std::size_t>(g.num_factors()) + 1, 0);
    std::size_t max_table = 1;
    for (int f = 0; f < g.num_factors(); ++f) {
      sbase_[static_cast<std::size_t>(f) + 1] = sbase_[static_cast<std::size_t>(f)] + g.factor(f).arity();
      max_table = std::max(max_table, g.factor(f).size());
      max_arity_ = std::max(max_arity_, g.factor(f).arity());
    }
    const int ns = sbase_.back();
    moff_.resize(static_cast<std::size_t>(ns) + 1, 0);
    slot_var_.resize(static_cast<std::size_t>(ns));
    for (int f = 0; f < g.num_factors(); ++f) {
      const Factor& fac = g.factor(f);
      for (int p = 0; p < fac.arity(); ++p) {
        const int s = sbase_[static_cast<std::size_t>(f)] + p;
        slot_var_[static_cast<std::size_t>(s)] = fac.scope()[static_cast<std::size_t>(p)];
        moff_[static_cast<std::size_t>(s) + 1] =
            moff_[static_cast<std::size_t>(s)] + fac.cardinalities()[static_cast<std::size_t>(p)];
      }
    }
    msg_.resize(static_cast<std::size_t>(moff_.back()));
    for (int s = 0; s < ns; ++s) {
      const int k = size_of(s);
      std::fill_n(msg_.data() + moff_[static_cast<std::size_t>(s)], k, max_ ? 0.0 : -std::log(static_cast<double>(k)));
    }
    nxt_ = msg_;
    for (int v = 0; v < n; ++v) recompute_lb(v);
    vals_.resize(max_table);
    const int kmax = std::max(1, g.max_cardinality());
    cav_.resize(static_cast<std::size_t>(std::max(max_arity_, 1)) * static_cast<std::size_t>(kmax));
    tmp_.resize(static_cast<std::size_t>(std::max(max_arity_, 1)) * static_cast<std::size_t>(kmax));
    labels_.resize(static_cast<std::size_t>(std::max(max_arity_, 1)));
    kmax_ = kmax;
  }

  double sweep_sequential() {
    double change = 0.0;
    for (int f = 0; f < g_.num_factors(); ++f) {
      const Factor& fac = g_.factor(f);
      if (fac.arity() == 0) continue;
      cavities(f, cav_.data());
      for (int p = 0; p < fac.arity(); ++p) message(f, p, cav_.data(), tmp_.data() + p * kmax_);
      for (int p = 0; p < fac.arity(); ++p) {
        const int s = sbase_[static_cast<std::size_t>(f)] + p;
        double* cur = msg_.data() + moff_[static_cast<std::size_t>(s)];
        change = std::max(change, commit(tmp_.data() + p * kmax_, cur, cur, size_of(s)));
      }
      for (VarIndex v : fac.scope()) recompute_lb(v);
    }
    return change;
  }

  double sweep_parallel() {
    double change = 0.0;
    for (int f = 0; f < g_.num_factors(); ++f) {
      const Factor& fac = g_.factor(f);
      if (fac.arity() == 0) continue;
      cavities(f, cav_.data());
      for (int p = 0; p < fac.arity(); ++p) {
        const int s = sbase_[static_cast<std::size_t>(f)] + p;
        message(f, p, cav_.data(), tmp_.data());
        change = std::max(change, commit(tmp_.data(), msg_.data() + moff_[static_cast<std::size_t>(s)],
                                         nxt_.data() + moff_[static_cast<std::size_t>(s)], size_of(s)));
      }
    }
    msg_.swap(nxt_);
    for (int v = 0; v < g_.num_variables(); ++v) recompute_lb(v);
    return change;
  }

  void residual_init() {
    cand_ = msg_;
    heap_.reset(sbase_.back());
    for (int f = 0; f < g_.num_factors(); ++f) refresh_factor(f, -1);
  }

  double residual_iteration(double tolerance) {
    const int ns = sbase_.back();
    for (int step = 0; step < ns; ++step) {
      if (heap_.top_key() < tolerance || heap_.top_key() == 0.0) break;
      const int s = heap_.top();
      std::copy_n(cand_.data() + moff_[static_cast<std::size_t>(s)], size_of(s),
                  msg_.data() + moff_[static_cast<std::size_t>(s)]);
      heap_.set(s, 0.0);
      const VarIndex v = slot_var_[static_cast<std::size_t>(s)];
      recompute_lb(v);
      const int f = factor_of_slot(s);
      for (const FactorSlot& fs : g_.factors_of(v)) {
        if (fs.factor == f) continue;
        refresh_factor(fs.factor, fs.position);
      }
      if (damping_ > 0.0) refresh_slot(f, s - sbase_[static_cast<std::size_t>(f)]);
    }
    return heap_.top_key();
  }

  bool beliefs(std::vector<Eigen::ArrayXd>& var, std::vector<Eigen::ArrayXd>& fac_beliefs) {
    bool ok = true;
    const int n = g_.num_variables();
    var.assign(static_cast<std::size_t>(n), Eigen::ArrayXd());
    for (int v = 0; v < n; ++v) {
      const int k = g_.cardinality(v);
      const double* l = lb_.data() + voff_[static_cast<std::size_t>(v)];
      Eigen::ArrayXd b(k);
      const double z = log_sum_exp(l, k);
      if (z == kNegInf) {
        b.setConstant(1.0 / k);
        ok = false;
      } else {
        for (int a = 0; a < k; ++a) b[a] = std::exp(l[a] - z);
      }
      var[static_cast<std::size_t>(v)] = std::move(b);
    }
    fac_beliefs.assign(static_cast<std::size_t>(g_.num_factors()), Eigen::ArrayXd());
    for (int f = 0; f < g_.num_factors(); ++f) {
      const Factor& fac = g_.factor(f);
      const std::size_t sz = fac.size();
      cavities(f, cav_.data());
      std::fill(labels_.begin(), labels_.end(), 0);
      for (std::size_t idx = 0; idx < sz; ++idx) {
        double val = fac.log_table()[static_cast<Eigen::Index>(idx)];
        for (int q = 0; q < fac.arity(); ++q)
          val += cav_[static_cast<std::size_t>(q * kmax_ + labels_[static_cast<std::size_t>(q)])];
        vals_[idx] = val;
        advance(fac, labels_.data());
      }
      const double z = log_sum_exp(vals_.data(), static_cast<int>(sz));
      Eigen::ArrayXd b(static_cast<Eigen::Index>(sz));
      if (z == kNegInf) {
        b.setConstant(1.0 / static_cast<double>(sz));
        ok = false;
      } else {
        for (std::size_t idx = 0; idx < sz; ++idx) b[static_cast<Eigen::Index>(idx)] = std::exp(vals_[idx] - z);
      }
      fac_beliefs[static_cast<std::size_t>(f)] = std::move(b);
    }
    return ok;
  }

  double bethe_log_z(const std::vector<Eigen::ArrayXd>& var, const std::vector<Eigen::ArrayXd>& fb) const {
    double lz = 0.0;
    for (int f = 0; f < g_.num_factors(); ++f) {
      const auto& t = g_.factor(f).log_table();
      const auto& b = fb[static_cast<std::size_t>(f)];
      for (Eigen::Index x = 0; x < b.size(); ++x) {
        if (b[x] <= 0.0) continue;
        lz += b[x] * (t[x] - std::log(b[x]));
      }
    }
    for (int v = 0; v < g_.num_variables(); ++v) {
      const int deg = static_cast<int>(g_.factors_of(v).size());
      double h = 0.0;
      const auto& b = var[static_cast<std::size_t>(v)];
      for (Eigen::Index x = 0; x < b.size(); ++x) {
        if (b[x] > 0.0) h += b[x] * std::log(b[x]);
      }
      lz += (deg - 1) * h;
    }
    return lz;
  }

  Assignment decode() {
    const int n = g_.num_variables();
    const std::vector<int> order = breadth_first_order(n, [&](int v, auto&& f) {
      for (const FactorSlot& fs : g_.factors_of(v)) {
        for (VarIndex u : g_.factor(fs.factor).scope()) f(u);
      }
    });
    std::vector<double> cond(static_cast<std::size_t>(kmax_));
    const auto score = [&](int v, const Assignment& x, double* s) {
      const int k = g_.cardinality(v);
      std::fill_n(s, k, 0.0);
      for (const FactorSlot& fs : g_.factors_of(v)) {
        conditioned(fs.factor, fs.position, x, cond.data());
        for (int a = 0; a < k; ++a) s[a] += cond[static_cast<std::size_t>(a)];
      }
    };
    LabelDomains domains(g_);
    return search_labelling(order, g_.cardinalities(), kmax_, domains, score, search_budget(n)).labels;
  }

 private:
  int size_of(int s) const {
    return static_cast<int>(moff_[static_cast<std::size_t>(s) + 1] - moff_[static_cast<std::size_t>(s)]);
  }
  int factor_of_slot(int s) const {
    const auto it = std::upper_bound(sbase_.begin(), sbase_.end(), s);
    return static_cast<int>(it - sbase_.begin()) - 1;
  }
  static void advance(const Factor& f, int* labels) {
    for (int q = 0; q < f.arity(); ++q) {
      if (++labels[q] < f.cardinalities()[static_cast<std::size_t>(q)]) return;
      labels[q] = 0;
    }
  }

  void recompute_lb(VarIndex v) {
    const int k = g_.cardinality(v);
    double* l = lb_.data() + voff_[static_cast<std::size_t>(v)];
    std::fill_n(l, k, 0.0);
    for (const FactorSlot& fs : g_.factors_of(v)) {
      const double* m =
          msg_.data() + moff_[static_cast<std::size_t>(sbase_[static_cast<std::size_t>(fs.factor)] + fs.position)];
      for (int a = 0; a < k; ++a) l[a] += m[a];
    }
  }

  // cav[q * kmax_ + a]: variable-to-factor message of scope position q of f.
  void cavities(int f, double* cav) const {
    const Factor& fac = g_.factor(f);
    for (int q = 0; q < fac.arity(); ++q) {
      const VarIndex u = fac.scope()[static_cast<std::size_t>(q)];
      const int k = g_.cardinality(u);
      const double* l = lb_.data() + voff_[static_cast<std::size_t>(u)];
      const double* m = msg_.data() + moff_[static_cast<std::size_t>(sbase_[static_cast<std::size_t>(f)] + q)];
      double* c = cav + q * kmax_;
      for (int a = 0; a < k; ++a) {
        if (m[a] != kNegInf && l[a] != kNegInf) {
          c[a] = l[a] - m[a];
        } else {
          double sum = 0.0;
          for (const FactorSlot& fs : g_.factors_of(u)) {
            if (fs.factor == f) continue;
            sum += msg_[static_cast<std::size_t>(
                moff_[static_cast<std::size_t>(sbase_[static_cast<std::size_t>(fs.factor)] + fs.position)] + a)];
          }
          c[a] = sum;
        }
      }
    }
  }

  // Normalised message of f to its scope position p, given the cavities.
  void message(int f, int p, const double* cav, double* out) {
    const Factor& fac = g_.factor(f);
    const int k = fac.cardinalities()[static_cast<std::size_t>(p)];
    const std::size_t sz = fac.size();
    const auto& t = fac.log_table();
    std::fill_n(out, k, kNegInf);
    std::fill(labels_.begin(), labels_.end(), 0);
    for (std::size_t idx = 0; idx < sz; ++idx) {
      double val = t[static_cast<Eigen::Index>(idx)];
      for (int q = 0; q < fac.arity(); ++q) {
        if (q != p) val += cav[q * kmax_ + labels_[static_cast<std::size_t>(q)]];
      }
      vals_[idx] = val;
      const int a = labels_[static_cast<std::size_t>(p)];
      out[a] = std::max(out[a], val);
      advance(fac, labels_.data());
    }
    if (!max_) {
      // out holds the maxima per label: second pass sums exp(val - max).
      tmp_sum_.assign(static_cast<std::size_t>(k), 0.0);
      const std::size_t st = fac.stride(p);
      for (std::size_t idx = 0; idx < sz; ++idx) {
        const int a = static_cast<int>((idx / st) % static_cast<std::size_t>(k));
        if (out[a] != kNegInf) tmp_sum_[static_cast<std::size_t>(a)] += std::exp(vals_[idx] - out[a]);
      }
      for (int a = 0; a < k; ++a) {
        if (out[a] != kNegInf) out[a] += std::log(tmp_sum_[static_cast<std::size_t>(a)]);
      }
    }
    normalise(out, k);
  }

  void normalise(double* m, int k) const {
    const double z = max_ ? *std::max_element(m, m + k) : log_sum_exp(m, k);
    if (z == kNegInf) {
      std::fill_n(m, k, max_ ? 0.0 : -std::log(static_cast<double>(k)));
      return;
    }
    for (int a = 0; a < k; ++a) m[a] -= z;
  }

  double commit(double* computed, const double* old, double* dst, int k) const {
    if (damping_ > 0.0) {
      for (int a = 0; a < k; ++a) computed[a] = log_mix(computed[a], old[a], damping_);
      normalise(computed, k);
    }
    double ch = 0.0;
    for (int a = 0; a < k; ++a) {
      ch = std::max(ch, std::abs(std::exp(computed[a]) - std::exp(old[a])));
      dst[a] = computed[a];
    }
    return ch;
  }

  // Candidates of every slot of f except scope position `skip`.
  void refresh_factor(int f, int skip) {
    const Factor& fac = g_.factor(f);
    if (fac.arity() == 0) return;
    cavities(f, cav_.data());
    for (int p = 0; p < fac.arity(); ++p) {
      if (p == skip) continue;
      const int s = sbase_[static_cast<std::size_t>(f)] + p;
      message(f, p, cav_.data(), tmp_.data());
      heap_.set(s, commit(tmp_.data(), msg_.data() + moff_[static_cast<std::size_t>(s)],
                          cand_.data() + moff_[static_cast<std::size_t>(s)], size_of(s)));
    }
  }

  void refresh_slot(int f, int p) {
    cavities(f, cav_.data());
    const int s = sbase_[static_cast<std::size_t>(f)] + p;
    message(f, p, cav_.data(), tmp_.data());
    heap_.set(s, commit(tmp_.data(), msg_.data() + moff_[static_cast<std::size_t>(s)],
                        cand_.data() + moff_[static_cast<std::size_t>(s)], size_of(s)));
  }

  // Message of f to position p with the fixed variables of x (label >= 0)
  // clamped, in the engine's semiring (unnormalised).
  // out[a]: the (max- or sum-) message of f to label a of its scope position
  // p with the variables fixed in x at their labels and the free ones weighted
  // by their cavities.
  void conditioned(int f, int p, const Assignment& x, double* out) {
    const Factor& fac = g_.factor(f);
    const int k = fac.cardinalities()[static_cast<std::size_t>(p)];
    cavities(f, cav_.data());
    const auto& t = fac.log_table();
    std::vector<double> acc(static_cast<std::size_t>(k), kNegInf);
    std::vector<std::vector<double>> terms(static_cast<std::size_t>(k));
    std::fill(labels_.begin(), labels_.end(), 0);
    for (std::size_t idx = 0; idx < fac.size(); ++idx) {
      bool consistent = true;
      double val = t[static_cast<Eigen::Index>(idx)];
      for (int q = 0; q < fac.arity() && consistent; ++q) {
        if (q == p) continue;
        const int fixed = x[static_cast<std::size_t>(fac.scope()[static_cast<std::size_t>(q)])];
        const int lab = labels_[static_cast<std::size_t>(q)];
        if (fixed >= 0) {
          consistent = (fixed == lab);
        } else {
          val += cav_[static_cast<std::size_t>(q * kmax_ + lab)];
        }
      }
      if (consistent) {
        const int a = labels_[static_cast<std::size_t>(p)];
        if (max_) {
          acc[static_cast<std::size_t>(a)] = std::max(acc[static_cast<std::size_t>(a)], val);
        } else {
          terms[static_cast<std::size_t>(a)].push_back(val);
        }
      }
      advance(fac, labels_.data());
    }
    for (int a = 0; a < k; ++a) {
      out[a] = max_ ? acc[static_cast<std::size_t>(a)]
                    : log_sum_exp(terms[static_cast<std::size_t>(a)].data(),
                                  static_cast<int>(terms[static_cast<std::size_t>(a)].size()));
    }
  }

  const FactorGraph& g_;
  bool max_;
  double damping_;
  int kmax_ = 1;
  int max_arity_ = 0;
  std::vector<std::int64_t> voff_;
  std::vector<double> lb_;
  std::vector<int> sbase_;
  std::vector<std::int64_t> moff_;
  std::vector<VarIndex> slot_var_;
  std::vector<double> msg_, nxt_, cand_;
  std::vector<double> vals_, cav_, tmp_, tmp_sum_;
  std::vector<int> labels_;
  ResidualHeap heap_;
};

}  // namespace

MarginalResult general_bp_marginals(const FactorGraph& g, const LoopyBpOptions& o, bool max_product) {
  GeneralEngine en(g, max_product, o.damping);
  MarginalResult r;
  iterate(en, control(o), r);
  const bool ok = en.beliefs(r.variable_beliefs, r.factor_beliefs);
  if (!max_product) r.log_z = ok ? en.bethe_log_z(r.variable_beliefs, r.factor_beliefs) : kNegInf;
  return r;
}

MapResult general_bp_map(const FactorGraph& g, const LoopyBpOptions& o, bool max_product) {
  GeneralEngine en(g, max_product, o.damping);
  MapResult r;
  iterate(en, control(o), r);
  r.assignment = en.decode();
  return r;
}

}  // namespace pgm::detail
