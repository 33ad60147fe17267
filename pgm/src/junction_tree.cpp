#include "pgm/junction_tree.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <tuple>

#include <sys/mman.h>
#include <unistd.h>

#include "detail/workspace.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/inference_error.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Products of state counts saturate here.
constexpr std::uint64_t kSaturated = std::uint64_t{1} << 63;

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > kSaturated / a) return kSaturated;
  return std::min(a * b, kSaturated);
}

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) { return std::min(a + b, kSaturated); }

// Large tables ask for transparent huge pages: faulting in hundreds of
// megabytes 4 KiB at a time costs more than the passes over them.
void advise_huge_pages(double* data, std::size_t size) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t bytes = size * sizeof(double);
  if (bytes >= 2 * kHuge) {
    const auto begin = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t first = (begin + kHuge - 1) / kHuge * kHuge;
    const std::uintptr_t last = (begin + bytes) / kHuge * kHuge;
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  }
}

// Exponentials are taken in blocks of this many entries, small enough to
// stay in the first-level cache and to need no temporary of table size.
constexpr std::size_t kExpBlock = 2048;

// x[k] = exp(x[k]) for n <= kExpBlock entries, exactly 0 where x[k] =
// -infinity (Eigen's vectorised exp clamps its argument and would return
// about 1e-308 there).
void exp_block(double* x, std::size_t n) {
  Eigen::Map<Eigen::ArrayXd> b(x, static_cast<Eigen::Index>(n));
  b = (b > -kInf).select(b.exp(), 0.0);
}

// x[k] = exp(x[k] - shift), exactly 0 where x[k] = -infinity.
void exp_in_place(double* x, std::size_t size, double shift) {
  for (std::size_t b = 0; b < size; b += kExpBlock) {
    const std::size_t n = std::min(kExpBlock, size - b);
    for (std::size_t k = 0; k < n; ++k) x[b + k] -= shift;
    exp_block(x + b, n);
  }
}

std::string gib(std::uint64_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g GiB", static_cast<double>(bytes) / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

bool contains(const std::vector<VarIndex>& sorted, VarIndex v) {
  return std::binary_search(sorted.begin(), sorted.end(), v);
}

void insert_sorted(std::vector<VarIndex>& sorted, VarIndex v) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), v);
  if (it == sorted.end() || *it != v) sorted.insert(it, v);
}

void erase_sorted(std::vector<VarIndex>& sorted, VarIndex v) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), v);
  if (it != sorted.end() && *it == v) sorted.erase(it);
}

// States of {v} and its neighbours, saturating at `cap` + 1.
std::uint64_t clique_states(const FactorGraph& g, VarIndex v, const std::vector<VarIndex>& nbrs, std::uint64_t cap) {
  std::uint64_t s = static_cast<std::uint64_t>(g.cardinality(v));
  for (VarIndex u : nbrs) {
    const auto k = static_cast<std::uint64_t>(g.cardinality(u));
    if (s > (cap + 1) / k) return cap + 1;
    s *= k;
  }
  return std::min(s, cap + 1);
}

// The elimination order and the elimination clique ({v} and its neighbours at
// the time v is eliminated) of each variable.
struct Elimination {
  std::vector<VarIndex> order;
  std::vector<std::vector<VarIndex>> clique;  // by variable, sorted
  std::uint64_t states = 0;                   // of all elimination cliques (saturating)
};

// How ties of the heuristic's score are broken.
enum class Ties {
  kFewestStates,  // the clique with fewer states, then the lower index
  kLowestIndex,   // the lower index (libDAI's rule)
};

Elimination eliminate(const FactorGraph& g, const JunctionTreeOptions& opt, Ties ties) {
  const int n = g.num_variables();
  std::vector<std::vector<VarIndex>> adj(static_cast<std::size_t>(n));
  for (const Factor& f : g.factors()) {
    for (VarIndex a : f.scope()) {
      for (VarIndex b : f.scope()) {
        if (a != b) insert_sorted(adj[static_cast<std::size_t>(a)], b);
      }
    }
  }
  const std::uint64_t cap = opt.max_clique_states == 0 ? kSaturated : opt.max_clique_states;
  const std::uint64_t memory_limit = opt.memory_limit();
  // Scores (primary, secondary); lower is eliminated first.
  auto score = [&](VarIndex v) -> std::pair<double, double> {
    const auto& nb = adj[static_cast<std::size_t>(v)];
    const double weight = std::log(static_cast<double>(clique_states(g, v, nb, std::uint64_t{1} << 62)));
    switch (opt.heuristic) {
      case EliminationHeuristic::kMinFill: {
        double fill = 0.0;
        for (std::size_t a = 0; a < nb.size(); ++a) {
          for (std::size_t b = a + 1; b < nb.size(); ++b) {
            if (!contains(adj[static_cast<std::size_t>(nb[a])], nb[b])) fill += 1.0;
          }
        }
        return {fill, ties == Ties::kFewestStates ? weight : 0.0};
      }
      case EliminationHeuristic::kMinDegree:
        return {static_cast<double>(nb.size()), ties == Ties::kFewestStates ? weight : 0.0};
      case EliminationHeuristic::kMinWeight:
      case EliminationHeuristic::kGiven: return {weight, 0.0};
    }
    return {0.0, 0.0};
  };

  Elimination e;
  e.clique.resize(static_cast<std::size_t>(n));
  std::vector<char> done(static_cast<std::size_t>(n), 0);
  using Key = std::tuple<double, double, VarIndex>;
  std::set<Key> queue;
  std::vector<Key> key(static_cast<std::size_t>(n));
  const bool given = opt.heuristic == EliminationHeuristic::kGiven;
  if (given) {
    if (opt.elimination_order.size() != static_cast<std::size_t>(n)) {
      throw OptionsError("junction tree: elimination_order has " + std::to_string(opt.elimination_order.size()) +
                         " entries, the graph has " + std::to_string(n) + " variables");
    }
    std::vector<char> seen(static_cast<std::size_t>(n), 0);
    for (VarIndex v : opt.elimination_order) {
      if (v < 0 || v >= n || seen[static_cast<std::size_t>(v)]) {
        throw OptionsError("junction tree: elimination_order is not a permutation of the " + std::to_string(n) +
                           " variables (entry " + std::to_string(v) + ")");
      }
      seen[static_cast<std::size_t>(v)] = 1;
    }
  } else {
    for (VarIndex v = 0; v < n; ++v) {
      const auto [p, s] = score(v);
      key[static_cast<std::size_t>(v)] = {p, s, v};
      queue.insert(key[static_cast<std::size_t>(v)]);
    }
  }
  std::vector<VarIndex> touched;
  for (int step = 0; step < n; ++step) {
    VarIndex v;
    if (given) {
      v = opt.elimination_order[static_cast<std::size_t>(step)];
    } else {
      v = std::get<2>(*queue.begin());
      queue.erase(queue.begin());
    }
    const auto vi = static_cast<std::size_t>(v);
    const std::vector<VarIndex> nb = adj[vi];
    const std::uint64_t states = clique_states(g, v, nb, cap);
    if (saturating_mul(states, sizeof(double)) > memory_limit) {
      // One clique alone is beyond the memory limit: no need to go on.
      throw InferenceError(
          "junction tree: eliminating variable " + std::to_string(v) + " (" + to_string(opt.heuristic) +
          " order, step " + std::to_string(step + 1) + ") forms a clique of " + std::to_string(nb.size() + 1) +
          " variables (width " + std::to_string(nb.size()) + ") whose table alone needs " +
          gib(saturating_mul(states, sizeof(double))) + ", more than the memory limit of " + gib(memory_limit) +
          " (max_memory_bytes); the model is too wide for exact inference on "
          "this machine");
    }
    if (opt.max_clique_states != 0 && states > cap) {
      throw InferenceError("junction tree: eliminating variable " + std::to_string(v) + " (" +
                           to_string(opt.heuristic) + " order, step " + std::to_string(step + 1) +
                           ") forms a clique of " + std::to_string(nb.size() + 1) + " variables with more than " +
                           std::to_string(cap) +
                           " states (max_clique_states); the model is too wide for exact "
                           "inference with this limit");
    }
    e.order.push_back(v);
    e.states = saturating_add(e.states, states);
    std::vector<VarIndex>& c = e.clique[vi];
    c = nb;
    insert_sorted(c, v);
    done[vi] = 1;
    for (VarIndex a : nb) {
      auto& na = adj[static_cast<std::size_t>(a)];
      erase_sorted(na, v);
      for (VarIndex b : nb) {
        if (a != b) insert_sorted(na, b);
      }
    }
    adj[vi].clear();
    if (given) continue;
    touched.clear();
    for (VarIndex a : nb) {
      touched.push_back(a);
      if (opt.heuristic == EliminationHeuristic::kMinFill) {
        for (VarIndex b : adj[static_cast<std::size_t>(a)]) touched.push_back(b);
      }
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    for (VarIndex u : touched) {
      const auto ui = static_cast<std::size_t>(u);
      if (done[ui]) continue;
      queue.erase(key[ui]);
      const auto [p, s] = score(u);
      key[ui] = {p, s, u};
      queue.insert(key[ui]);
    }
  }
  return e;
}

// Visits a table over variables with cardinalities `cards` (first fastest)
// together with the index j into a table over a subset of them, whose index
// grows by inc[p] when position p grows by one. Entries are visited in runs
// of consecutive indices i .. i + run - 1 sharing one j (the leading
// positions that do not enter the subset): fn(i, j, run). `labels` is
// scratch.
template <typename Fn>
void for_each_run(const std::vector<int>& cards, const std::vector<std::size_t>& inc, std::size_t size,
                  std::vector<int>& labels, Fn&& fn) {
  const std::size_t k = cards.size();
  std::size_t first = 0;
  std::size_t run = 1;
  while (first < k && inc[first] == 0) run *= static_cast<std::size_t>(cards[first++]);
  labels.assign(k, 0);
  std::size_t j = 0;
  for (std::size_t i = 0; i < size; i += run) {
    fn(i, j, run);
    for (std::size_t p = first; p < k; ++p) {
      if (++labels[p] < cards[p]) {
        j += inc[p];
        break;
      }
      labels[p] = 0;
      j -= inc[p] * static_cast<std::size_t>(cards[p] - 1);
    }
  }
}

// A clique table: its layout, and its entries in the solve's table storage.
struct Table {
  std::vector<VarIndex> vars;
  std::vector<int> cards;
  std::size_t offset = 0;  // of the first entry in the table storage
  std::size_t size = 0;    // product of cards
  double* log = nullptr;   // first variable fastest; from collect on
  Eigen::Map<Eigen::ArrayXd> array() const { return {log, static_cast<Eigen::Index>(size)}; }
};

// Per-position increments (into `inc`) of the index into a table over `sub`
// (cards taken from the graph) when the position of `vars` grows by one.
void increments(const FactorGraph& g, const std::vector<VarIndex>& vars, const std::vector<VarIndex>& sub,
                std::vector<std::size_t>& inc) {
  inc.assign(vars.size(), 0);
  std::size_t stride = 1;
  for (VarIndex s : sub) {
    const auto it = std::find(vars.begin(), vars.end(), s);
    assert(it != vars.end());
    inc[static_cast<std::size_t>(it - vars.begin())] = stride;
    stride *= static_cast<std::size_t>(g.cardinality(s));
  }
}

std::size_t sub_size(const FactorGraph& g, const std::vector<VarIndex>& sub) {
  std::size_t s = 1;
  for (VarIndex v : sub) s *= static_cast<std::size_t>(g.cardinality(v));
  return s;
}

enum class Reduce { kSum, kMax };

// Storage that grows and never shrinks, uninitialised: Eigen's allocation
// (16-byte aligned, as every table was when each had an array of its own, so
// that the vectorised passes split each table at the same entries).
struct Storage {
  Eigen::ArrayXd data;
  // At least `size` entries; the old contents are not kept.
  double* reserve(std::size_t size) {
    if (static_cast<std::size_t>(data.size()) < size) {
      data = Eigen::ArrayXd();  // the old block goes before the new one comes
      data.resize(static_cast<Eigen::Index>(size));
      advise_huge_pages(data.data(), size);
    }
    return data.data();
  }
};

// Entries of every table start at a multiple of this many doubles (64 bytes)
// of the storage.
constexpr std::size_t kTableAlign = 8;
std::size_t aligned_up(std::size_t n) { return (n + kTableAlign - 1) / kTableAlign * kTableAlign; }

// The scratch of the passes over the tables.
struct Scratch {
  std::vector<int> labels;
  std::vector<std::size_t> inc;
  std::vector<double> block = std::vector<double>(kExpBlock);
  std::vector<std::pair<std::size_t, std::size_t>> runs;  // (separator entry, length) of the buffered runs
  std::vector<double> acc;
  std::vector<double> down;
  std::vector<int> prefix_cards;
  std::vector<VarIndex> prefix;
};

// Marginal of `t` onto `sub` in log space (log-sum-exp or max), written to
// m[0 .. states of sub). Sum: a first pass finds each separator entry's
// maximum, a second sums exp(x - max) onto it, so nothing over- or underflows
// relative to the largest entry of its own separator state; the differences
// are gathered into blocks so that the exponentials are vectorised even when
// the runs of one separator entry are short.
void marginal(const FactorGraph& g, const Table& t, const std::vector<VarIndex>& sub, Reduce reduce, double* m,
              Scratch& w) {
  increments(g, t.vars, sub, w.inc);
  const std::size_t size = t.size;
  const std::size_t sub_states = sub_size(g, sub);
  std::fill_n(m, sub_states, -kInf);
  const double* x = t.log;
  for_each_run(t.cards, w.inc, size, w.labels, [&](std::size_t i, std::size_t j, std::size_t run) {
    double top = m[j];
    for (std::size_t k = i; k < i + run; ++k) top = std::max(top, x[k]);
    m[j] = top;
  });
  if (reduce == Reduce::kMax) return;
  std::vector<double>& acc = w.acc;
  acc.assign(sub_states, 0.0);
  constexpr std::size_t kBlock = kExpBlock;
  double* buf = w.block.data();
  auto& runs = w.runs;
  runs.clear();
  std::size_t used = 0;
  const auto flush = [&] {
    exp_block(buf, used);
    std::size_t off = 0;
    for (const auto& [j, len] : runs) {
      double sum = 0.0;
      for (std::size_t k = off; k < off + len; ++k) sum += buf[k];
      acc[j] += sum;
      off += len;
    }
    used = 0;
    runs.clear();
  };
  for_each_run(t.cards, w.inc, size, w.labels, [&](std::size_t i, std::size_t j, std::size_t run) {
    const double top = m[j];
    if (top == -kInf) return;
    // Long runs go through the buffer in pieces.
    for (std::size_t done = 0; done < run;) {
      if (used == kBlock) flush();
      const std::size_t n = std::min(run - done, kBlock - used);
      for (std::size_t k = 0; k < n; ++k) buf[used + k] = x[i + done + k] - top;
      runs.emplace_back(j, n);
      used += n;
      done += n;
    }
  });
  flush();
  for (std::size_t j = 0; j < sub_states; ++j) {
    if (m[j] > -kInf) m[j] += std::log(acc[j]);
  }
}

// Sum of the probability table of `t` onto `sub`, added to m[0 .. states of
// sub) (which the caller has zeroed).
void summed(const FactorGraph& g, const Table& t, const std::vector<VarIndex>& sub, double* m, Scratch& w) {
  increments(g, t.vars, sub, w.inc);
  const Eigen::Map<Eigen::ArrayXd> p = t.array();
  for_each_run(t.cards, w.inc, t.size, w.labels, [&](std::size_t i, std::size_t j, std::size_t run) {
    m[j] += p.segment(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(run)).sum();
  });
}

// t(x) += s(x restricted to sub).
void absorb(const FactorGraph& g, Table& t, const std::vector<VarIndex>& sub, const double* s, Scratch& w) {
  increments(g, t.vars, sub, w.inc);
  Eigen::Map<Eigen::ArrayXd> x = t.array();
  for_each_run(t.cards, w.inc, t.size, w.labels, [&](std::size_t i, std::size_t j, std::size_t run) {
    x.segment(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(run)) += s[j];
  });
}

// One term of a clique table: a table over `scope` (first variable fastest).
struct Term {
  const std::vector<VarIndex>* scope;
  const double* table;
};

// The sum of `terms` (scopes inside t.vars: the clique's factors and the
// messages of its children) into t.log, built over growing prefixes of the
// layout: the table over the first j + 1 variables is K_j copies of the one
// over the first j, plus the terms whose slowest variable is the j-th. A term
// therefore costs one pass over the prefix it needs, not over the whole
// clique (a clique of 8 variables with 11 labels and 28 pairwise factors:
// about 8 passes instead of 28). `by_last` is scratch.
void build_table(const FactorGraph& g, Table& t, const std::vector<Term>& terms,
                 std::vector<std::vector<const Term*>>& by_last, Scratch& w) {
  const std::size_t n = t.vars.size();
  if (by_last.size() < n) by_last.resize(n);
  for (std::size_t j = 0; j < n; ++j) by_last[j].clear();
  for (const Term& term : terms) {
    std::size_t last = 0;
    for (VarIndex v : *term.scope) {
      const auto pos = static_cast<std::size_t>(std::find(t.vars.begin(), t.vars.end(), v) - t.vars.begin());
      last = std::max(last, pos);
    }
    by_last[last].push_back(&term);
  }
  double* x = t.log;
  x[0] = 0.0;
  std::size_t size = 1;
  w.prefix.clear();
  w.prefix_cards.clear();
  for (std::size_t j = 0; j < n; ++j) {
    const auto k = static_cast<std::size_t>(t.cards[j]);
    for (std::size_t a = 1; a < k; ++a) std::copy_n(x, size, x + a * size);
    size *= k;
    w.prefix.push_back(t.vars[j]);
    w.prefix_cards.push_back(t.cards[j]);
    for (const Term* term : by_last[j]) {
      increments(g, w.prefix, *term->scope, w.inc);
      const double* phi = term->table;
      for_each_run(w.prefix_cards, w.inc, size, w.labels, [&](std::size_t i, std::size_t jj, std::size_t run) {
        const double add = phi[jj];
        for (std::size_t e = i; e < i + run; ++e) x[e] += add;
      });
    }
  }
}

// The layout of a structure's tables and the tree order: everything a solve
// needs besides the tables themselves, for every graph of one structure.
struct Layout {
  std::vector<Table> tables;
  std::vector<int> preorder;  // parents before children
  std::vector<std::vector<int>> children;
  std::vector<std::vector<FactorIndex>> factors;  // multiplied into each clique
  std::vector<std::size_t> up_offset;             // of each clique's message to its parent
  std::size_t table_entries = 0;                  // of the table storage (with alignment)
  std::size_t up_entries = 0;                     // of the message storage
  // For marginals: the variables whose belief each clique gives, and (once
  // factor_beliefs asked for them) the factors.
  std::vector<std::vector<VarIndex>> vars_of;
  std::vector<std::vector<FactorIndex>> factors_of;
  bool have_factors_of = false;
};

void make_layout(const FactorGraph& g, const JunctionTreeStructure& s, Layout& c) {
  const std::size_t m = s.cliques.size();
  c.tables.assign(m, Table{});
  // Table layout: a pass over a clique table for a sub-scope visits runs of
  // consecutive entries as long as the product of the cardinalities of the
  // leading variables outside the sub-scope. Variables that take part in few
  // passes (factors multiplied in, separator messages) therefore come first.
  std::vector<std::vector<std::pair<int, VarIndex>>> weight(m);
  for (std::size_t q = 0; q < m; ++q) {
    for (VarIndex v : s.cliques[q]) weight[q].push_back({0, v});
  }
  auto add_weight = [&](std::size_t q, const std::vector<VarIndex>& sub, int w) {
    for (auto& [count, v] : weight[q]) {
      if (std::find(sub.begin(), sub.end(), v) != sub.end()) count += w;
    }
  };
  for (FactorIndex f = 0; f < g.num_factors(); ++f) {
    const int q = s.factor_clique[static_cast<std::size_t>(f)];
    if (q >= 0) add_weight(static_cast<std::size_t>(q), g.factor(f).scope(), 1);
  }
  for (std::size_t q = 0; q < m; ++q) {
    if (s.parent[q] < 0) continue;
    add_weight(q, s.separators[q], 3);
    add_weight(static_cast<std::size_t>(s.parent[q]), s.separators[q], 3);
  }
  c.factors.assign(m, {});
  for (FactorIndex f = 0; f < g.num_factors(); ++f) {
    const int q = s.factor_clique[static_cast<std::size_t>(f)];
    if (q >= 0) c.factors[static_cast<std::size_t>(q)].push_back(f);
  }
  c.table_entries = 0;
  for (std::size_t q = 0; q < m; ++q) {
    Table& t = c.tables[q];
    std::sort(weight[q].begin(), weight[q].end());
    for (const auto& [count, v] : weight[q]) t.vars.push_back(v);
    for (VarIndex v : t.vars) t.cards.push_back(g.cardinality(v));
    t.size = sub_size(g, t.vars);
    t.offset = c.table_entries;
    c.table_entries += aligned_up(t.size);
  }
  c.up_offset.assign(m, 0);
  c.up_entries = 0;
  for (std::size_t q = 0; q < m; ++q) {
    if (s.parent[q] < 0) continue;
    c.up_offset[q] = c.up_entries;
    c.up_entries += sub_size(g, s.separators[q]);
  }
  std::vector<std::vector<int>>& children = c.children;
  children.assign(m, {});
  std::vector<int> stack;
  for (std::size_t q = 0; q < m; ++q) {
    if (s.parent[q] < 0) {
      stack.push_back(static_cast<int>(q));
    } else {
      children[static_cast<std::size_t>(s.parent[q])].push_back(static_cast<int>(q));
    }
  }
  c.preorder.clear();
  while (!stack.empty()) {
    const int q = stack.back();
    stack.pop_back();
    c.preorder.push_back(q);
    for (int ch : children[static_cast<std::size_t>(q)]) stack.push_back(ch);
  }
  c.vars_of.assign(m, {});
  for (VarIndex v = 0; v < g.num_variables(); ++v) {
    c.vars_of[static_cast<std::size_t>(s.variable_clique[static_cast<std::size_t>(v)])].push_back(v);
  }
  c.factors_of.clear();
  c.have_factors_of = false;
}

// Each factor's belief from the smallest clique holding its scope: the
// cliques of its first variable are the candidates.
void make_factors_of(const FactorGraph& g, const JunctionTreeStructure& s, Layout& c) {
  const std::size_t m = s.cliques.size();
  c.factors_of.assign(m, {});
  std::vector<std::vector<int>> cliques_of(static_cast<std::size_t>(g.num_variables()));
  std::vector<std::uint64_t> states(m, 1);
  for (std::size_t q = 0; q < m; ++q) {
    for (VarIndex v : s.cliques[q]) {
      cliques_of[static_cast<std::size_t>(v)].push_back(static_cast<int>(q));
      states[q] = saturating_mul(states[q], static_cast<std::uint64_t>(g.cardinality(v)));
    }
  }
  for (FactorIndex f = 0; f < g.num_factors(); ++f) {
    int q = s.factor_clique[static_cast<std::size_t>(f)];
    if (q < 0) continue;
    const auto& scope = g.factor(f).scope();
    for (int cand : cliques_of[static_cast<std::size_t>(scope[0])]) {
      const auto& clique = s.cliques[static_cast<std::size_t>(cand)];
      if (states[static_cast<std::size_t>(cand)] < states[static_cast<std::size_t>(q)] &&
          std::all_of(scope.begin(), scope.end(), [&](VarIndex v) { return contains(clique, v); })) {
        q = cand;
      }
    }
    c.factors_of[static_cast<std::size_t>(q)].push_back(f);
  }
  c.have_factors_of = true;
}

}  // namespace

// Everything a solve allocates besides its result, kept by
// JunctionTree::Workspace: the structure and layout of the graph solved last
// (with what they were built from, to tell whether the next graph has the
// same), the table and message storage, and the scratch of the passes.
struct detail::JunctionTreeBuffers {
  // What the structure was built from.
  bool have_structure = false;
  std::vector<int> cards;
  std::vector<VarIndex> scopes;  // every factor's scope, one after the other
  std::vector<std::size_t> scope_ends;
  EliminationHeuristic heuristic = EliminationHeuristic::kMinFill;
  std::vector<VarIndex> given_order;
  std::uint64_t max_clique_states = 0;
  std::uint64_t memory_limit = 0;

  JunctionTreeStructure structure;
  Layout layout;
  Storage tables, up;
  Scratch scratch;
  std::vector<Term> terms;
  std::vector<std::vector<const Term*>> by_last;
  std::vector<double> root_log_z;  // by clique
  std::vector<VarIndex> one;       // a one-variable scope
};

template class SolverWorkspace<detail::JunctionTreeBuffers>;

namespace {

using Buffers = detail::JunctionTreeBuffers;

bool same_structure(const Buffers& b, const FactorGraph& g, const JunctionTreeOptions& o) {
  if (!b.have_structure || b.cards != g.cardinalities() || b.heuristic != o.heuristic ||
      b.given_order != o.elimination_order || b.max_clique_states != o.max_clique_states ||
      b.memory_limit != o.memory_limit() || b.scope_ends.size() != static_cast<std::size_t>(g.num_factors())) {
    return false;
  }
  std::size_t begin = 0;
  for (FactorIndex f = 0; f < g.num_factors(); ++f) {
    const auto& scope = g.factor(f).scope();
    const std::size_t end = b.scope_ends[static_cast<std::size_t>(f)];
    if (end - begin != scope.size() || !std::equal(scope.begin(), scope.end(), b.scopes.begin() + begin)) return false;
    begin = end;
  }
  return true;
}

// The structure and layout of `g` in `b`: kept when `g` has the structure of
// the graph solved last with these options, else built anew; then the tables
// and messages placed in their storage.
void prepare(const JunctionTree& jt, const FactorGraph& g, Buffers& b) {
  const JunctionTreeOptions& o = jt.options();
  if (!same_structure(b, g, o)) {
    b.have_structure = false;
    b.structure = jt.structure(g);  // throws for a model too wide
    make_layout(g, b.structure, b.layout);
    b.cards = g.cardinalities();
    b.scopes.clear();
    b.scope_ends.clear();
    for (const Factor& f : g.factors()) {
      b.scopes.insert(b.scopes.end(), f.scope().begin(), f.scope().end());
      b.scope_ends.push_back(b.scopes.size());
    }
    b.heuristic = o.heuristic;
    b.given_order = o.elimination_order;
    b.max_clique_states = o.max_clique_states;
    b.memory_limit = o.memory_limit();
    b.have_structure = true;
  }
  double* tables = b.tables.reserve(b.layout.table_entries);
  for (Table& t : b.layout.tables) t.log = tables + t.offset;
  b.up.reserve(b.layout.up_entries);
}

// Sum of the constant factors (those of an empty scope), in factor order.
double constant_of(const FactorGraph& g, const JunctionTreeStructure& s) {
  double constant = 0.0;
  for (FactorIndex f = 0; f < g.num_factors(); ++f) {
    if (s.factor_clique[static_cast<std::size_t>(f)] < 0) constant += g.factor(f).log_table()[0];
  }
  return constant;
}

// Leaves to roots: each clique's table is built from its factors and its
// children's messages, then sends its marginal on the separator up.
void collect(const FactorGraph& g, Buffers& b, Reduce reduce) {
  const JunctionTreeStructure& s = b.structure;
  Layout& c = b.layout;
  double* up = b.up.data.data();
  for (auto it = c.preorder.rbegin(); it != c.preorder.rend(); ++it) {
    const auto q = static_cast<std::size_t>(*it);
    b.terms.clear();
    for (FactorIndex f : c.factors[q]) b.terms.push_back({&g.factor(f).scope(), g.factor(f).log_table().data()});
    for (int ch : c.children[q]) {
      const auto ci = static_cast<std::size_t>(ch);
      b.terms.push_back({&s.separators[ci], up + c.up_offset[ci]});
    }
    build_table(g, c.tables[q], b.terms, b.by_last, b.scratch);
    if (s.parent[q] < 0) continue;
    marginal(g, c.tables[q], s.separators[q], reduce, up + c.up_offset[q], b.scratch);
  }
}

}  // namespace

namespace {

constexpr EnumName<EliminationHeuristic> kHeuristicNames[] = {{EliminationHeuristic::kMinFill, "min_fill"},
                                                              {EliminationHeuristic::kMinDegree, "min_degree"},
                                                              {EliminationHeuristic::kMinWeight, "min_weight"},
                                                              {EliminationHeuristic::kGiven, "given"}};

}  // namespace

std::string to_string(EliminationHeuristic h) { return std::string(name_of(kHeuristicNames, h, "min_fill")); }

EliminationHeuristic parse_elimination_heuristic(std::string_view text) {
  return parse_name<OptionsError>(kHeuristicNames, text, "elimination heuristic");
}

void JunctionTreeOptions::validate() const {
  if (heuristic != EliminationHeuristic::kGiven && !elimination_order.empty()) {
    throw OptionsError("junction tree: elimination_order is set but heuristic is not 'given'");
  }
}

std::uint64_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return saturating_mul(static_cast<std::uint64_t>(pages), static_cast<std::uint64_t>(page));
}

std::uint64_t JunctionTreeOptions::memory_limit() const {
  if (max_memory_bytes != 0) return max_memory_bytes;
  const std::uint64_t physical = physical_memory_bytes();
  // Unknown physical memory: 4 GiB.
  if (physical == 0) return std::uint64_t{4} << 30;
  return static_cast<std::uint64_t>(kDefaultMemoryFraction * static_cast<double>(physical));
}

std::uint64_t JunctionTreeStructure::table_bytes() const {
  return saturating_mul(saturating_add(total_clique_states, total_separator_states), sizeof(double));
}

int JunctionTreeStructure::width() const {
  int w = -1;
  for (const auto& c : cliques) w = std::max(w, static_cast<int>(c.size()) - 1);
  return w;
}

JunctionTree::JunctionTree(Options options) : options_(std::move(options)) { options_.validate(); }

JunctionTreeStructure JunctionTree::structure(const FactorGraph& graph) const {
  // Min-fill and min-degree tie often; which tie rule gives the smaller tree
  // depends on the model (Pedigree_11: 6.8e6 clique states with index ties,
  // 4.2e7 with state ties), so both are tried and the smaller is kept.
  Elimination e;
  if (options_.heuristic == EliminationHeuristic::kMinFill || options_.heuristic == EliminationHeuristic::kMinDegree) {
    std::optional<Elimination> by_states, by_index;
    std::optional<InferenceError> error;
    try {
      by_states = eliminate(graph, options_, Ties::kFewestStates);
    } catch (const InferenceError& x) {
      error = x;
    }
    try {
      by_index = eliminate(graph, options_, Ties::kLowestIndex);
    } catch (const InferenceError& x) {
      if (!error) error = x;
    }
    if (!by_states && !by_index) throw *error;
    e = std::move(!by_index || (by_states && by_states->states <= by_index->states) ? *by_states : *by_index);
  } else {
    e = eliminate(graph, options_, Ties::kFewestStates);
  }
  const int n = graph.num_variables();
  JunctionTreeStructure s;
  s.elimination_order = e.order;
  std::vector<int> pos(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) pos[static_cast<std::size_t>(e.order[static_cast<std::size_t>(k)])] = k;
  // Parent variable in the elimination tree: the first-eliminated other member
  // of the clique.
  std::vector<VarIndex> parent_var(static_cast<std::size_t>(n), -1);
  std::vector<std::vector<VarIndex>> child_vars(static_cast<std::size_t>(n));
  for (VarIndex v = 0; v < n; ++v) {
    VarIndex best = -1;
    for (VarIndex u : e.clique[static_cast<std::size_t>(v)]) {
      if (u != v && (best < 0 || pos[static_cast<std::size_t>(u)] < pos[static_cast<std::size_t>(best)])) best = u;
    }
    parent_var[static_cast<std::size_t>(v)] = best;
    if (best >= 0) child_vars[static_cast<std::size_t>(best)].push_back(v);
  }
  // A clique that is a child's clique minus the child is not maximal: it is
  // represented by that child's clique.
  std::vector<int> rep(static_cast<std::size_t>(n), -1);
  for (VarIndex v : e.order) {
    const auto vi = static_cast<std::size_t>(v);
    for (VarIndex u : child_vars[vi]) {
      if (e.clique[static_cast<std::size_t>(u)].size() == e.clique[vi].size() + 1) {
        rep[vi] = rep[static_cast<std::size_t>(u)];
        break;
      }
    }
    if (rep[vi] < 0) {
      rep[vi] = static_cast<int>(s.cliques.size());
      s.cliques.push_back(e.clique[vi]);
    }
  }
  const std::size_t m = s.cliques.size();
  s.parent.assign(m, -1);
  s.separators.assign(m, {});
  for (VarIndex u = 0; u < n; ++u) {
    const VarIndex v = parent_var[static_cast<std::size_t>(u)];
    if (v < 0) continue;
    const int a = rep[static_cast<std::size_t>(u)];
    const int b = rep[static_cast<std::size_t>(v)];
    if (a == b) continue;
    assert(s.parent[static_cast<std::size_t>(a)] < 0);
    s.parent[static_cast<std::size_t>(a)] = b;
    auto& sep = s.separators[static_cast<std::size_t>(a)];
    const auto& ca = s.cliques[static_cast<std::size_t>(a)];
    const auto& cb = s.cliques[static_cast<std::size_t>(b)];
    std::set_intersection(ca.begin(), ca.end(), cb.begin(), cb.end(), std::back_inserter(sep));
  }
  std::vector<std::uint64_t> clique_states_of(m, 1);
  for (std::size_t q = 0; q < m; ++q) {
    for (VarIndex v : s.cliques[q])
      clique_states_of[q] = saturating_mul(clique_states_of[q], static_cast<std::uint64_t>(graph.cardinality(v)));
  }
  s.variable_clique.resize(static_cast<std::size_t>(n));
  for (VarIndex v = 0; v < n; ++v) s.variable_clique[static_cast<std::size_t>(v)] = rep[static_cast<std::size_t>(v)];
  for (std::size_t q = 0; q < m; ++q) {
    for (VarIndex v : s.cliques[q]) {
      int& best = s.variable_clique[static_cast<std::size_t>(v)];
      if (clique_states_of[q] < clique_states_of[static_cast<std::size_t>(best)]) best = static_cast<int>(q);
    }
  }
  s.factor_clique.resize(static_cast<std::size_t>(graph.num_factors()));
  for (FactorIndex f = 0; f < graph.num_factors(); ++f) {
    const auto& scope = graph.factor(f).scope();
    VarIndex first = -1;
    for (VarIndex v : scope) {
      if (first < 0 || pos[static_cast<std::size_t>(v)] < pos[static_cast<std::size_t>(first)]) first = v;
    }
    s.factor_clique[static_cast<std::size_t>(f)] = first < 0 ? -1 : rep[static_cast<std::size_t>(first)];
  }
  std::size_t largest = 0;
  for (std::size_t q = 0; q < m; ++q) {
    if (clique_states_of[q] > s.largest_clique_states) largest = q;
    s.largest_clique_states = std::max(s.largest_clique_states, clique_states_of[q]);
    s.total_clique_states = saturating_add(s.total_clique_states, clique_states_of[q]);
    std::uint64_t sep = 1;
    for (VarIndex v : s.separators[q]) sep = saturating_mul(sep, static_cast<std::uint64_t>(graph.cardinality(v)));
    if (s.parent[q] >= 0) s.total_separator_states = saturating_add(s.total_separator_states, sep);
  }
  const std::uint64_t limit = options_.memory_limit();
  if (s.table_bytes() > limit) {
    const std::string physical = gib(physical_memory_bytes());
    throw InferenceError("junction tree: exact inference needs " + gib(s.table_bytes()) + " for its tables (width " +
                         std::to_string(s.width()) + ", largest clique " + std::to_string(s.cliques[largest].size()) +
                         " variables with " + std::to_string(s.largest_clique_states) + " states, " +
                         std::to_string(s.total_clique_states) + " clique states in all, " +
                         to_string(options_.heuristic) + " order), more than the limit of " + gib(limit) +
                         (options_.max_memory_bytes != 0
                              ? std::string(" (max_memory_bytes)")
                              : " (half of the " + physical + " of physical memory; max_memory_bytes)") +
                         "; the model is too wide for exact inference on this machine");
  }
  return s;
}

namespace {

// Exact marginals with the buffers of `b` (see JunctionTree::solve_marginals).
MarginalResult solve_marginals_in(const JunctionTree& jt, const FactorGraph& graph, Buffers& b) {
  const Stopwatch watch;
  prepare(jt, graph, b);
  const JunctionTreeStructure& s = b.structure;
  Layout& c = b.layout;
  Scratch& w = b.scratch;
  collect(graph, b, Reduce::kSum);
  const bool factor_beliefs = jt.options().factor_beliefs;
  if (factor_beliefs && !c.have_factors_of) make_factors_of(graph, s, c);
  MarginalResult r;
  const std::size_t m = s.cliques.size();
  b.root_log_z.assign(m, 0.0);
  r.variable_beliefs.resize(static_cast<std::size_t>(graph.num_variables()));
  // Every factor but the constant ones gets its belief from a clique below.
  if (factor_beliefs) r.factor_beliefs.resize(static_cast<std::size_t>(graph.num_factors()));
  const double* up = b.up.data.data();
  std::vector<VarIndex>& one = b.one;
  one.resize(1);
  // Roots to leaves, parents first. When a clique's turn comes its table is
  // calibrated (its parent's message is in); it becomes probabilities
  // relative to its largest entry, in place, gives the beliefs it holds (and,
  // for a root, its tree's share of log Z) and sends each child the sum onto
  // their separator divided by what the child sent up (0/0 taken as 0).
  for (int q : c.preorder) {
    const auto qi = static_cast<std::size_t>(q);
    const Table& t = c.tables[qi];
    Eigen::Map<Eigen::ArrayXd> prob = t.array();  // from here on probabilities / exp(mx)
    const double mx = prob.maxCoeff();
    if (mx == -kInf) {
      prob.setConstant(1.0 / static_cast<double>(prob.size()));
    } else {
      exp_in_place(prob.data(), t.size, mx);
    }
    if (s.parent[qi] < 0) b.root_log_z[qi] = mx == -kInf ? -kInf : mx + std::log(prob.sum());
    auto belief = [&](const std::vector<VarIndex>& sub, Eigen::ArrayXd& out) {
      out = Eigen::ArrayXd::Zero(static_cast<Eigen::Index>(sub_size(graph, sub)));
      summed(graph, t, sub, out.data(), w);
      const double total = out.sum();
      if (total > 0.0) {
        out /= total;
      } else {
        out.setConstant(1.0 / static_cast<double>(out.size()));
      }
    };
    for (VarIndex v : c.vars_of[qi]) {
      one[0] = v;
      belief(one, r.variable_beliefs[static_cast<std::size_t>(v)]);
    }
    if (factor_beliefs) {
      for (FactorIndex f : c.factors_of[qi])
        belief(graph.factor(f).scope(), r.factor_beliefs[static_cast<std::size_t>(f)]);
    }
    for (int ch : c.children[qi]) {
      const auto ci = static_cast<std::size_t>(ch);
      const std::vector<VarIndex>& sep = s.separators[ci];
      std::vector<double>& down = w.down;
      down.assign(sub_size(graph, sep), 0.0);
      summed(graph, t, sep, down.data(), w);
      const double* from_child = up + c.up_offset[ci];
      for (std::size_t j = 0; j < down.size(); ++j) {
        if (from_child[j] == -kInf) {
          down[j] = 0.0;
        } else {
          down[j] = down[j] > 0.0 && mx > -kInf ? std::log(down[j]) + mx - from_child[j] : -kInf;
        }
      }
      absorb(graph, c.tables[ci], sep, down.data(), w);
    }
  }
  if (factor_beliefs) {
    for (FactorIndex f = 0; f < graph.num_factors(); ++f) {
      if (s.factor_clique[static_cast<std::size_t>(f)] < 0)
        r.factor_beliefs[static_cast<std::size_t>(f)] = Eigen::ArrayXd::Ones(1);
    }
  }
  double log_z = constant_of(graph, s);
  for (std::size_t q = 0; q < m; ++q) {
    if (s.parent[q] < 0) log_z += b.root_log_z[q];
  }
  r.log_z = std::isnan(log_z) ? -kInf : log_z;
  finish_single_pass(r, watch, StopReason::kExact);
  return r;
}

// An exact MAP assignment with the buffers of `b` (see JunctionTree::solve_map).
MapResult solve_map_in(const JunctionTree& jt, const FactorGraph& graph, Buffers& b) {
  const Stopwatch watch;
  prepare(jt, graph, b);
  const JunctionTreeStructure& s = b.structure;
  const Layout& c = b.layout;
  Scratch& w = b.scratch;
  collect(graph, b, Reduce::kMax);
  Assignment a(static_cast<std::size_t>(graph.num_variables()), 0);
  // Traceback: each clique picks its best entry consistent with the labels
  // its parent already fixed on the separator.
  for (int q : c.preorder) {
    const auto qi = static_cast<std::size_t>(q);
    const Table& t = c.tables[qi];
    const auto& sep = s.separators[qi];
    std::size_t target = 0;
    std::size_t stride = 1;
    for (VarIndex v : sep) {
      target += stride * static_cast<std::size_t>(a[static_cast<std::size_t>(v)]);
      stride *= static_cast<std::size_t>(graph.cardinality(v));
    }
    increments(graph, t.vars, sep, w.inc);
    std::size_t best = 0;
    double best_value = -kInf;
    bool found = false;
    for_each_run(t.cards, w.inc, t.size, w.labels, [&](std::size_t i, std::size_t j, std::size_t run) {
      if (j != target) return;
      for (std::size_t k = i; k < i + run; ++k) {
        const double x = t.log[k];
        if (!found || x > best_value) {
          found = true;
          best = k;
          best_value = x;
        }
      }
    });
    for (std::size_t p = 0; p < t.vars.size(); ++p) {
      const auto k = static_cast<std::size_t>(t.cards[p]);
      a[static_cast<std::size_t>(t.vars[p])] = static_cast<int>(best % k);
      best /= k;
    }
  }
  MapResult r;
  r.energy = graph.energy(a);
  r.assignment = std::move(a);
  r.lower_bound = r.energy;
  finish_single_pass(r, watch, StopReason::kExact);
  return r;
}

}  // namespace

MarginalResult JunctionTree::solve_marginals(const FactorGraph& graph) const {
  Buffers b;
  return solve_marginals_in(*this, graph, b);
}

MarginalResult JunctionTree::solve_marginals(const FactorGraph& graph, Workspace& workspace) const {
  return solve_marginals_in(*this, graph, detail::buffers_of(workspace));
}

MarginalResult JunctionTree::solve_marginals_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return solve_marginals(graph, detail::workspace_in<Workspace>(slot));
}

MapResult JunctionTree::solve_map(const FactorGraph& graph) const {
  Buffers b;
  return solve_map_in(*this, graph, b);
}

MapResult JunctionTree::solve_map(const FactorGraph& graph, Workspace& workspace) const {
  return solve_map_in(*this, graph, detail::buffers_of(workspace));
}

MapResult JunctionTree::solve_map_reusing(const FactorGraph& graph, WorkspaceSlot& slot) const {
  return solve_map(graph, detail::workspace_in<Workspace>(slot));
}

}  // namespace pgm
