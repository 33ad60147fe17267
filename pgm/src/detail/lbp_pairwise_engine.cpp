#include "lbp_pairwise_engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "lbp_run_control.hpp"

namespace pgm::detail {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
// Largest span of finite log-potentials in one table the pairwise fast path takes.
constexpr double kMaxFastSpan = 700.0;
// Products are rescaled when their largest entry falls below this.
constexpr double kRescaleBelow = 1e-150;

// Reductions with four independent accumulators: the short vectors of the
// pairwise path are otherwise bound by the latency of one dependency chain.
// These and the message helpers below are forced inline: with a fixed length
// they unroll into a few instructions on registers, while as calls they would
// make the compiler keep the vectors in memory. K > 0 fixes k = K and works on
// pairs of entries (GCC vector extension; SSE2 registers), which the compiler
// does not find on its own for these reductions; every lane does the same
// operations in the same order as the scalar code, so the results agree.

using Pair = double __attribute__((vector_size(16)));

[[gnu::always_inline]] inline Pair load_pair(const double* p) {
  Pair v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

[[gnu::always_inline]] inline void store_pair(double* p, Pair v) { std::memcpy(p, &v, sizeof v); }

// Largest of k >= 1 entries that are all >= 0 (products of probabilities).
// Starting from x[0] rather than 0 gives the same maximum without a compare
// against a constant per accumulator.
template <int K>
[[gnu::always_inline]] inline double max_of(const double* x, int k) {
  if constexpr (K >= 2) {
    Pair m = load_pair(x);
    for (int a = 2; a + 2 <= K; a += 2) {
      const Pair p = load_pair(x + a);
      m = p > m ? p : m;
    }
    double r = m[1] > m[0] ? m[1] : m[0];
    if constexpr (K % 2 == 1) r = x[K - 1] > r ? x[K - 1] : r;
    return r;
  }
  double m0 = x[0], m1 = x[0], m2 = x[0], m3 = x[0];
  int a = 0;
  for (; a + 4 <= k; a += 4) {
    m0 = std::max(m0, x[a]);
    m1 = std::max(m1, x[a + 1]);
    m2 = std::max(m2, x[a + 2]);
    m3 = std::max(m3, x[a + 3]);
  }
  for (; a < k; ++a) m0 = std::max(m0, x[a]);
  return std::max(std::max(m0, m1), std::max(m2, m3));
}

template <int K>
[[gnu::always_inline]] inline double sum_of(const double* x, int k) {
  if constexpr (K >= 4) {
    // Lanes (s0, s1) and (s2, s3) of the scalar code.
    Pair lo = {0.0, 0.0};
    Pair hi = {0.0, 0.0};
    int a = 0;
    for (; a + 4 <= K; a += 4) {
      lo += load_pair(x + a);
      hi += load_pair(x + a + 2);
    }
    double s0 = lo[0];
    for (; a < K; ++a) s0 += x[a];
    return (s0 + lo[1]) + (hi[0] + hi[1]);
  }
  if constexpr (K > 0) k = K;
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int a = 0;
  for (; a + 4 <= k; a += 4) {
    s0 += x[a];
    s1 += x[a + 1];
    s2 += x[a + 2];
    s3 += x[a + 3];
  }
  for (; a < k; ++a) s0 += x[a];
  return (s0 + s1) + (s2 + s3);
}

// Largest |x - y| over k >= 1 finite entries, and copies x to dst (which may
// alias y: each pair of y is read before that pair of dst is written). As in
// max_of, the scalar accumulators start from an entry; the pairs start from 0,
// which is below every |x - y|.
template <int K>
[[gnu::always_inline]] inline double max_abs_diff_copy(const double* x, const double* y, double* dst, int k) {
  if constexpr (K >= 2) {
    Pair m = {0.0, 0.0};
    for (int a = 0; a + 2 <= K; a += 2) {
      const Pair xv = load_pair(x + a);
      const Pair d = xv - load_pair(y + a);
      const Pair nd = -d;
      const Pair ad = d > nd ? d : nd;
      m = ad > m ? ad : m;
      store_pair(dst + a, xv);
    }
    double r = m[1] > m[0] ? m[1] : m[0];
    if constexpr (K % 2 == 1) {
      const double d = std::abs(x[K - 1] - y[K - 1]);
      r = d > r ? d : r;
      dst[K - 1] = x[K - 1];
    }
    return r;
  }
  if constexpr (K > 0) k = K;
  double m0 = std::abs(x[0] - y[0]), m1 = m0;
  int a = 0;
  for (; a + 2 <= k; a += 2) {
    m0 = std::max(m0, std::abs(x[a] - y[a]));
    m1 = std::max(m1, std::abs(x[a + 1] - y[a + 1]));
  }
  for (; a < k; ++a) m0 = std::max(m0, std::abs(x[a] - y[a]));
  std::copy_n(x, k, dst);
  return std::max(m0, m1);
}

class PairwiseEngine {
 public:
  static bool fits(const PairwiseModel& m) {
    auto span_ok = [](const double* t, std::size_t n) {
      double mx = kNegInf;
      double mn = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < n; ++k) {
        if (t[k] == kNegInf) continue;
        mx = std::max(mx, t[k]);
        mn = std::min(mn, t[k]);
      }
      return mx == kNegInf || mx - mn <= kMaxFastSpan;
    };
    for (int v = 0; v < m.num_variables(); ++v) {
      if (!span_ok(m.unary(v).data(), m.unary(v).size())) return false;
    }
    for (int e = 0; e < m.num_edges(); ++e) {
      const auto& ed = m.edges()[static_cast<std::size_t>(e)];
      const auto n = static_cast<std::size_t>(m.cardinality(ed.i)) * static_cast<std::size_t>(m.cardinality(ed.j));
      if (!span_ok(m.pairwise().data() + ed.offset, n)) return false;
    }
    return true;
  }

  // Takes over the buffers of `b` (their capacity) for its lifetime and gives
  // them back when destroyed; the hot loops then work on members of the
  // engine itself, as without a workspace. `parallel`: the schedule needs a
  // second message array.
  PairwiseEngine(const PairwiseModel& m, bool max_product, double damping, bool parallel, BpBuffers& b)
      : m_(m),
        max_(max_product),
        damping_(damping),
        buffers_(b),
        uoff_(std::move(b.uoff)),
        phi_(std::move(b.phi)),
        table_(std::move(b.table)),
        moff_(std::move(b.moff)),
        msg_(std::move(b.msg)),
        nxt_(std::move(b.nxt)),
        cand_(std::move(b.cand)),
        cav_(std::move(b.cav)),
        ioff_(std::move(b.ioff)),
        in_(std::move(b.in)),
        out_(std::move(b.out)),
        prefix_(std::move(b.prefix)),
        suffix_(std::move(b.suffix)),
        c_(std::move(b.c)),
        tmp_(std::move(b.tmp)),
        table_shift_(std::move(b.table_shift)),
        la_(std::move(b.la)),
        lb_(std::move(b.lb)),
        heap_(std::move(b.heap)) {
    const int n = m.num_variables();
    const int ne = m.num_edges();
    kmax_ = std::max(1, m.max_cardinality());
    uoff_.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int v = 0; v < n; ++v)
      uoff_[static_cast<std::size_t>(v) + 1] = uoff_[static_cast<std::size_t>(v)] + m.cardinality(v);
    phi_.resize(static_cast<std::size_t>(uoff_.back()));
    for (int v = 0; v < n; ++v)
      to_linear(m.unary(v).data(), m.unary(v).size(), phi_.data() + uoff_[static_cast<std::size_t>(v)]);
    // Every exp-table once (edge e's at Edge::offset / 2), then every
    // transpose at the same offsets: a sweep reads two streams of whole
    // tables. (With each transpose next to its table, as in the model, a sweep
    // at K = 5 took 25 % longer. One block rather than two also keeps the C
    // library from handing the memory back to the system after every solve.)
    table_.resize(m.pairwise().size());
    transposes_ = m.pairwise().size() / 2;
    table_shift_.resize(static_cast<std::size_t>(ne));
    for (int e = 0; e < ne; ++e) {
      const auto& ed = m.edges()[static_cast<std::size_t>(e)];
      const int ki = m.cardinality(ed.i);
      const int kj = m.cardinality(ed.j);
      const auto sz = static_cast<std::size_t>(ki) * static_cast<std::size_t>(kj);
      double* t = table_.data() + (ed.offset >> 1);
      table_shift_[static_cast<std::size_t>(e)] = to_linear(m.pairwise().data() + ed.offset, sz, t);
      double* tt = table_.data() + transposes_ + (ed.offset >> 1);
      for (int y = 0; y < kj; ++y) {
        for (int x = 0; x < ki; ++x) tt[y + kj * x] = t[x + ki * y];
      }
    }
    moff_.assign(2 * static_cast<std::size_t>(ne) + 1, 0);
    for (int e = 0; e < ne; ++e) {
      const auto& ed = m.edges()[static_cast<std::size_t>(e)];
      moff_[2 * static_cast<std::size_t>(e) + 1] = moff_[2 * static_cast<std::size_t>(e)] + m.cardinality(ed.j);
      moff_[2 * static_cast<std::size_t>(e) + 2] = moff_[2 * static_cast<std::size_t>(e) + 1] + m.cardinality(ed.i);
    }
    msg_.resize(static_cast<std::size_t>(moff_.back()));
    for (int d = 0; d < 2 * ne; ++d) {
      const int k = size_of(d);
      std::fill(msg_.begin() + moff_[static_cast<std::size_t>(d)],
                msg_.begin() + moff_[static_cast<std::size_t>(d) + 1], max_ ? 1.0 : 1.0 / k);
    }
    if (parallel) nxt_ = msg_;
    ioff_.assign(static_cast<std::size_t>(n) + 1, 0);
    in_.clear();
    out_.clear();
    in_.reserve(2 * static_cast<std::size_t>(ne));
    out_.reserve(2 * static_cast<std::size_t>(ne));
    int max_degree = 0;
    for (int v = 0; v < n; ++v) {
      for (const auto& inc : m.incident(v)) {
        const int d_out = 2 * inc.edge + (inc.is_first ? 0 : 1);
        in_.push_back(d_out ^ 1);
        out_.push_back(d_out);
      }
      ioff_[static_cast<std::size_t>(v) + 1] = static_cast<std::int64_t>(in_.size());
      max_degree = std::max(max_degree, static_cast<int>(m.incident(v).size()));
    }
    prefix_.resize(static_cast<std::size_t>(max_degree + 1) * static_cast<std::size_t>(kmax_));
    suffix_.resize(static_cast<std::size_t>(kmax_));
    c_.resize(static_cast<std::size_t>(kmax_));
    tmp_.resize(static_cast<std::size_t>(kmax_));
  }

  ~PairwiseEngine() {
    buffers_.uoff = std::move(uoff_);
    buffers_.phi = std::move(phi_);
    buffers_.table = std::move(table_);
    buffers_.moff = std::move(moff_);
    buffers_.msg = std::move(msg_);
    buffers_.nxt = std::move(nxt_);
    buffers_.cand = std::move(cand_);
    buffers_.cav = std::move(cav_);
    buffers_.ioff = std::move(ioff_);
    buffers_.in = std::move(in_);
    buffers_.out = std::move(out_);
    buffers_.prefix = std::move(prefix_);
    buffers_.suffix = std::move(suffix_);
    buffers_.c = std::move(c_);
    buffers_.tmp = std::move(tmp_);
    buffers_.table_shift = std::move(table_shift_);
    buffers_.la = std::move(la_);
    buffers_.lb = std::move(lb_);
    buffers_.heap = std::move(heap_);
  }
  PairwiseEngine(const PairwiseEngine&) = delete;
  PairwiseEngine& operator=(const PairwiseEngine&) = delete;

  double sweep_sequential() { return max_ ? sweep<true, false>() : sweep<false, false>(); }
  double sweep_parallel() {
    const double ch = max_ ? sweep<true, true>() : sweep<false, true>();
    msg_.swap(nxt_);
    return ch;
  }

  void residual_init() {
    cand_ = msg_;
    heap_.reset(2 * m_.num_edges());
    for (int v = 0; v < m_.num_variables(); ++v) refresh(v, -1, -1);
  }

  // As many single updates as there are messages, largest residual first.
  double residual_iteration(double tolerance) {
    const int nm = 2 * m_.num_edges();
    for (int step = 0; step < nm; ++step) {
      if (heap_.top_key() < tolerance || heap_.top_key() == 0.0) break;
      const int d = heap_.top();
      std::copy_n(cand_.data() + moff_[static_cast<std::size_t>(d)], size_of(d),
                  msg_.data() + moff_[static_cast<std::size_t>(d)]);
      heap_.set(d, 0.0);
      refresh(target_of(d), d ^ 1, -1);
      // With damping the message is not yet at its computed value: recompute it.
      if (damping_ > 0.0) refresh(source_of(d), -1, d);
    }
    return heap_.top_key();
  }

  // Beliefs; returns false when some belief was all zero (a contradiction).
  bool beliefs(std::vector<Eigen::ArrayXd>& var, std::vector<Eigen::ArrayXd>* edge) {
    bool ok = true;
    const int n = m_.num_variables();
    var.assign(static_cast<std::size_t>(n), Eigen::ArrayXd());
    // The cavity of v towards message d has the size of the reverse message
    // d ^ 1, so one flat buffer laid out like the messages holds them all.
    std::vector<double>& cav = cav_;
    cav.resize(edge ? msg_.size() : 0);
    for (int v = 0; v < n; ++v) {
      const int k = m_.cardinality(v);
      const double* full = cavities<0>(v, msg_.data(), -1, -1, [&](std::int64_t t, const double* c) {
        if (edge)
          std::copy_n(c, k, cav.data() + moff_[static_cast<std::size_t>(out_[static_cast<std::size_t>(t)] ^ 1)]);
      });
      Eigen::ArrayXd bv = Eigen::Map<const Eigen::ArrayXd>(full, k);
      const double s = bv.sum();
      if (s > 0.0) {
        bv /= s;
      } else {
        bv.setConstant(1.0 / k);
        ok = false;
      }
      var[static_cast<std::size_t>(v)] = std::move(bv);
    }
    if (edge) {
      edge_energy_ = 0.0;
      la_.resize(static_cast<std::size_t>(kmax_));
      lb_.resize(static_cast<std::size_t>(kmax_));
      edge->assign(static_cast<std::size_t>(m_.num_edges()), Eigen::ArrayXd());
      for (int e = 0; e < m_.num_edges(); ++e) {
        const auto& ed = m_.edges()[static_cast<std::size_t>(e)];
        const int ki = m_.cardinality(ed.i);
        const int kj = m_.cardinality(ed.j);
        const double* a = cav.data() + moff_[2 * static_cast<std::size_t>(e) + 1];  // cavity of i towards j
        const double* bb = cav.data() + moff_[2 * static_cast<std::size_t>(e)];     // cavity of j towards i
        Eigen::ArrayXd be(ki * kj);
        const double* t = table_.data() + (ed.offset >> 1);
        for (int y = 0; y < kj; ++y) {
          for (int x = 0; x < ki; ++x)
            be[x + ki * y] = a[static_cast<std::size_t>(x)] * t[x + ki * y] * bb[static_cast<std::size_t>(y)];
        }
        const double s = be.sum();
        if (s > 0.0) {
          be /= s;
        } else {
          be.setConstant(1.0 / (ki * kj));
          ok = false;
        }
        // Max-product reports no log Z.
        if (!max_ && s > 0.0) edge_energy_ += bethe_edge_term(e, a, bb, be, s);
        (*edge)[static_cast<std::size_t>(e)] = std::move(be);
      }
    }
    return ok;
  }

  // Bethe log Z (the Bethe free energy of a pairwise MRF) from the variable
  // beliefs and the edge terms that beliefs() summed with the edge beliefs.
  double bethe_log_z(const std::vector<Eigen::ArrayXd>& var) const {
    double lz = m_.constant() + edge_energy_;
    for (int v = 0; v < m_.num_variables(); ++v) {
      const int deg = static_cast<int>(ioff_[static_cast<std::size_t>(v) + 1] - ioff_[static_cast<std::size_t>(v)]);
      const auto u = m_.unary(v);
      const auto& bv = var[static_cast<std::size_t>(v)];
      double h = 0.0;
      for (int x = 0; x < bv.size(); ++x) {
        const double p = bv[x];
        if (p <= 0.0) continue;
        h += p * (std::log(p) - u[static_cast<std::size_t>(x)]);
      }
      lz += (deg - 1) * h;
    }
    return lz;
  }

  // The search state lives in the buffers (not taken over by the engine:
  // only the decoding uses it).
  Assignment decode() const {
    const int n = m_.num_variables();
    LabelSearch& search = buffers_.search;
    breadth_first_order(
        n,
        [&](int v, auto&& f) {
          for (const auto& inc : m_.incident(v)) f(inc.other);
        },
        search.order, search.queued);
    const auto score = [&](int v, const Assignment& x, double* s) {
      const int k = m_.cardinality(v);
      const auto u = m_.unary(v);
      for (int a = 0; a < k; ++a) s[a] = u[static_cast<std::size_t>(a)];
      auto t = ioff_[static_cast<std::size_t>(v)];
      for (const auto& inc : m_.incident(v)) {
        const int xo = x[static_cast<std::size_t>(inc.other)];
        if (xo >= 0) {
          for (int a = 0; a < k; ++a) {
            s[a] += inc.is_first ? m_.edge_value(inc.edge, a, xo) : m_.edge_value(inc.edge, xo, a);
          }
        } else {
          const double* in = msg_.data() + moff_[static_cast<std::size_t>(in_[static_cast<std::size_t>(t)])];
          for (int a = 0; a < k; ++a) s[a] += std::log(in[a]);
        }
        ++t;
      }
    };
    search.domains.reset(m_);
    return search_labelling(search.order, m_.cardinalities(), kmax_, search.domains, score, search_budget(n), search)
        .labels;
  }

 private:
  // The Bethe edge term sum p (E(x, y) + u_i(x) + u_j(y) - log p) of edge e
  // whose normalised belief be came from the cavities a (of i) and b (of j)
  // with normaliser s: log p = log a(x) + E(x, y) - shift + log b(y) - log s,
  // so E cancels and ki + kj logarithms replace ki * kj.
  double bethe_edge_term(int e, const double* a, const double* b, const Eigen::ArrayXd& be, double s) {
    const auto& ed = m_.edges()[static_cast<std::size_t>(e)];
    const int ki = m_.cardinality(ed.i);
    const int kj = m_.cardinality(ed.j);
    const auto ui = m_.unary(ed.i);
    const auto uj = m_.unary(ed.j);
    for (int x = 0; x < ki; ++x) la_[static_cast<std::size_t>(x)] = a[x] > 0.0 ? std::log(a[x]) : 0.0;
    for (int y = 0; y < kj; ++y) lb_[static_cast<std::size_t>(y)] = b[y] > 0.0 ? std::log(b[y]) : 0.0;
    double term = 0.0, mass = 0.0;
    for (int y = 0; y < kj; ++y) {
      for (int x = 0; x < ki; ++x) {
        const double p = be[x + ki * y];
        if (p <= 0.0) continue;
        term += p * (ui[static_cast<std::size_t>(x)] + uj[static_cast<std::size_t>(y)] -
                     la_[static_cast<std::size_t>(x)] - lb_[static_cast<std::size_t>(y)]);
        mass += p;
      }
    }
    return term + mass * (table_shift_[static_cast<std::size_t>(e)] + std::log(s));
  }

  // out = exp(t - max t); returns max t (the shift), -inf when all are zero.
  static double to_linear(const double* t, std::size_t n, double* out) {
    double mx = kNegInf;
    for (std::size_t k = 0; k < n; ++k) mx = std::max(mx, t[k]);
    for (std::size_t k = 0; k < n; ++k) out[k] = mx == kNegInf ? 0.0 : std::exp(t[k] - mx);
    return mx;
  }

  int size_of(int d) const {
    return static_cast<int>(moff_[static_cast<std::size_t>(d) + 1] - moff_[static_cast<std::size_t>(d)]);
  }
  int target_of(int d) const {
    const auto& ed = m_.edges()[static_cast<std::size_t>(d / 2)];
    return (d & 1) ? ed.i : ed.j;
  }
  int source_of(int d) const { return target_of(d ^ 1); }

  // Label counts up to this get loops of fixed length: the compiler unrolls
  // them and keeps short vectors (a message being summed, the suffix product)
  // in registers. The fixed and the general code do the same operations in the
  // same order, so they give the same messages.
  static constexpr int kFixedLabels = 16;

  // Divides by the largest entry when it has become tiny, so long products do
  // not underflow (the scale cancels in every normalisation). K > 0 fixes k.
  template <int K>
  [[gnu::always_inline]] static void rescale_if_tiny(double* x, int k) {
    if constexpr (K > 0) k = K;
    const double mx = max_of<K>(x, k);
    if (mx < kRescaleBelow && mx > 0.0) {
      // Divide rather than multiply by 1 / mx: for a subnormal mx that
      // reciprocal overflows.
      for (int a = 0; a < k; ++a) x[a] /= mx;
    }
  }

  // q = p * in, then rescaled if tiny. The restrict-qualified arguments let
  // the compiler vectorise the fixed-length loops.
  template <int K>
  [[gnu::always_inline]] static void product(const double* __restrict__ p, const double* __restrict__ in,
                                             double* __restrict__ q, int k) {
    if constexpr (K > 0) k = K;
    for (int a = 0; a < k; ++a) q[a] = p[a] * in[a];
    rescale_if_tiny<K>(q, k);
  }

  // x *= in, then rescaled if tiny.
  template <int K>
  [[gnu::always_inline]] static void multiply(double* __restrict__ x, const double* __restrict__ in, int k) {
    if constexpr (K > 0) k = K;
    for (int a = 0; a < k; ++a) x[a] *= in[a];
    rescale_if_tiny<K>(x, k);
  }

  // For every incidence t of v (except the outgoing message `skip`, or only
  // `only` when >= 0): the cavity phi_v * prod of incoming messages but the one
  // through t, from prefix and suffix products (no division, so zeros need no
  // special case). Calls sink(t, cavity). Returns the full product. K > 0 is
  // the cardinality of v.
  template <int K, class Sink>
  const double* cavities(int v, const double* msgs, int skip, int only, Sink&& sink) {
    const int k = K > 0 ? K : m_.cardinality(v);
    const auto t0 = ioff_[static_cast<std::size_t>(v)];
    const int deg = static_cast<int>(ioff_[static_cast<std::size_t>(v) + 1] - t0);
    double* pre = prefix_.data();
    std::copy_n(phi_.data() + uoff_[static_cast<std::size_t>(v)], k, pre);
    for (int t = 0; t < deg; ++t) {
      const double* in = msgs + moff_[static_cast<std::size_t>(in_[static_cast<std::size_t>(t0 + t)])];
      product<K>(pre + static_cast<std::ptrdiff_t>(t) * k, in, pre + static_cast<std::ptrdiff_t>(t + 1) * k, k);
    }
    double* suf = suffix_.data();
    std::fill_n(suf, k, 1.0);
    double* c = c_.data();
    for (int t = deg - 1; t >= 0; --t) {
      const int d = out_[static_cast<std::size_t>(t0 + t)];
      if (d != skip && (only < 0 || d == only)) {
        product<K>(pre + static_cast<std::ptrdiff_t>(t) * k, suf, c, k);
        sink(t0 + t, static_cast<const double*>(c));
      }
      if (t > 0) multiply<K>(suf, msgs + moff_[static_cast<std::size_t>(in_[static_cast<std::size_t>(t0 + t)])], k);
    }
    return pre + static_cast<std::ptrdiff_t>(deg) * k;
  }

  // Computes message d from the cavity c of its source, normalised and
  // damped, writes it to dst (which may alias old, its current value) and
  // returns its largest entry change. K > 0: the source has K labels, and the
  // fixed path applies when the target has K too.
  template <bool Max, int K>
  double send(int d, const double* __restrict__ c, const double* old, double* dst) {
    const auto& ed = m_.edges()[static_cast<std::size_t>(d / 2)];
    // out(r) = op_s A(r, s) c(s) with A column-major rows x cols: a sum of
    // scaled contiguous columns, independent across r (no reduction chain).
    // i to j uses the transposed table, j to i the table itself.
    const bool to_j = (d & 1) == 0;
    const double* a = table_.data() + (to_j ? transposes_ : 0) + (ed.offset >> 1);
    const int rows = m_.cardinality(to_j ? ed.j : ed.i);
    if constexpr (K > 0) {
      if (rows == K) return send_from<Max, K>(a, K, K, c, old, dst);
    }
    return send_from<Max, 0>(a, rows, m_.cardinality(to_j ? ed.i : ed.j), c, old, dst);
  }

  // send() on the table a (rows x cols); R > 0 fixes rows = cols = R.
  template <bool Max, int R>
  [[gnu::always_inline]] double send_from(const double* __restrict__ a, int rows, int cols,
                                          const double* __restrict__ c, const double* old, double* dst) {
    if constexpr (R > 0) {
      rows = R;
      cols = R;
    }
    double fixed[R > 0 ? R : 1];
    double* __restrict__ out = R > 0 ? fixed : tmp_.data();
    std::fill_n(out, rows, 0.0);
    // Two columns per iteration halve the loop overhead of short columns.
#pragma GCC unroll 2
    for (int s = 0; s < cols; ++s) {
      const double* __restrict__ col = a + static_cast<std::ptrdiff_t>(rows) * s;
      const double cs = c[s];
      for (int r = 0; r < rows; ++r) out[r] = Max ? std::max(out[r], col[r] * cs) : out[r] + col[r] * cs;
    }
    normalise<Max, R>(out, rows);
    return commit<Max, R>(out, old, dst, rows);
  }

  template <bool Max, int K>
  [[gnu::always_inline]] static void normalise(double* m, int k) {
    if constexpr (K > 0) k = K;
    const double s = Max ? max_of<K>(m, k) : sum_of<K>(m, k);
    if (s > 0.0) {
      const double inv = 1.0 / s;
      for (int a = 0; a < k; ++a) m[a] *= inv;
    } else {
      std::fill_n(m, k, Max ? 1.0 : 1.0 / k);
    }
  }

  // dst = damped(computed, old); returns the largest entry change against old.
  // dst may alias old.
  template <bool Max, int K>
  [[gnu::always_inline]] double commit(double* computed, const double* old, double* dst, int k) const {
    if (damping_ > 0.0) {
      for (int a = 0; a < k; ++a) computed[a] = (1.0 - damping_) * computed[a] + damping_ * old[a];
      if (Max) normalise<true, K>(computed, k);
    }
    return max_abs_diff_copy<K>(computed, old, dst, k);
  }

  // One pass over the nodes in index order; Parallel writes into nxt_ from
  // msg_, otherwise messages are replaced in place (each node sees the latest).
  template <bool Max, bool Parallel>
  double sweep() {
    double change = 0.0;
    double* dst = Parallel ? nxt_.data() : msg_.data();
    for (int v = 0; v < m_.num_variables(); ++v) {
      change = std::max(change, update_by_size<Max>(std::make_integer_sequence<int, kFixedLabels>(), v, dst));
    }
    return change;
  }

  template <bool Max, int... K>
  double update_by_size(std::integer_sequence<int, K...>, int v, double* dst) {
    const int k = m_.cardinality(v);
    double change = 0.0;
    if (!((k == K + 1 && (change = update<Max, K + 1>(v, dst), true)) || ...)) change = update<Max, 0>(v, dst);
    return change;
  }

  // The messages out of v, written into dst (msg_ or nxt_); K > 0 is the
  // cardinality of v.
  template <bool Max, int K>
  double update(int v, double* dst) {
    double change = 0.0;
    cavities<K>(v, msg_.data(), -1, -1, [&](std::int64_t t, const double* c) {
      const int d = out_[static_cast<std::size_t>(t)];
      const auto off = moff_[static_cast<std::size_t>(d)];
      change = std::max(change, send<Max, K>(d, c, msg_.data() + off, dst + off));
    });
    return change;
  }

  // Candidates (and heap keys) of the messages out of v: all but `skip`, or only `only`.
  void refresh(int v, int skip, int only) {
    cavities<0>(v, msg_.data(), skip, only, [&](std::int64_t t, const double* c) {
      const int d = out_[static_cast<std::size_t>(t)];
      const auto off = moff_[static_cast<std::size_t>(d)];
      const double r = max_ ? send<true, 0>(d, c, msg_.data() + off, cand_.data() + off)
                            : send<false, 0>(d, c, msg_.data() + off, cand_.data() + off);
      heap_.set(d, r);
    });
  }

  const PairwiseModel& m_;
  bool max_;
  double damping_;
  int kmax_ = 1;
  BpBuffers& buffers_;  // where the buffers go back to
  std::vector<std::int64_t> uoff_;
  std::vector<double> phi_;
  std::vector<double> table_;   // the exp-tables, then their transposes
  std::size_t transposes_ = 0;  // where the transposes start in table_
  std::vector<std::int64_t> moff_;
  std::vector<double> msg_;
  std::vector<double> nxt_;   // parallel schedule only
  std::vector<double> cand_;  // residual schedule only
  std::vector<double> cav_;   // cavities of beliefs()
  std::vector<std::int64_t> ioff_;
  std::vector<int> in_, out_;
  std::vector<double> prefix_, suffix_, c_, tmp_;
  std::vector<double> table_shift_;  // per edge: the max log-potential taken out of its exp-table
  std::vector<double> la_, lb_;      // logs of the two cavities of one edge
  ResidualHeap heap_;
  double edge_energy_ = 0.0;  // sum over the edges of the Bethe edge terms (see beliefs)
};

}  // namespace

bool pairwise_bp_fits(const PairwiseModel& m) { return PairwiseEngine::fits(m); }

MarginalResult pairwise_bp_marginals(const PairwiseModel& m, const LoopyBpOptions& o, bool max_product,
                                     BpBuffers& buffers, std::size_t factor_belief_capacity) {
  PairwiseEngine en(m, max_product, o.damping, o.schedule == BpSchedule::kParallel, buffers);
  MarginalResult r;
  r.factor_beliefs.reserve(factor_belief_capacity);
  iterate(en, control(o), r);
  const bool ok = en.beliefs(r.variable_beliefs, &r.factor_beliefs);
  if (!max_product) r.log_z = ok ? en.bethe_log_z(r.variable_beliefs) : kNegInf;
  return r;
}

MapResult pairwise_bp_map(const PairwiseModel& m, const LoopyBpOptions& o, bool max_product, BpBuffers& buffers) {
  PairwiseEngine en(m, max_product, o.damping, o.schedule == BpSchedule::kParallel, buffers);
  MapResult r;
  iterate(en, control(o), r);
  r.assignment = en.decode();
  return r;
}

}  // namespace pgm::detail
