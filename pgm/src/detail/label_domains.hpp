#pragma once
// The labels each variable can still take under the zero potentials of a
// model, kept arc consistent while labels are fixed one by one (generalised
// arc consistency, Mackworth 1977): a label stays while every factor with a
// zero entry has, for it, an entry of non-zero potential whose other labels
// are all still possible. Removing labels this way never removes a label of a
// labelling of non-zero probability, and a domain that runs empty proves that
// the labels fixed so far have no such completion. Changes are recorded on a
// trail, so a search can undo them to any earlier mark.

#include <algorithm>
#include <cstddef>
#include <utility>
#include <cstdint>
#include <vector>

#include "pgm/factor_graph.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm::detail {

class LabelDomains {
 public:
  /// No variables; reset() before use.
  LabelDomains() = default;
  /// Constraints from every factor of `graph` that has a zero entry.
  explicit LabelDomains(const FactorGraph& graph) { reset(graph); }
  /// Constraints from the zero entries of the unaries and edges of `model`.
  explicit LabelDomains(const PairwiseModel& model) { reset(model); }

  /// The same as constructing anew, in the capacity of the buffers held.
  void reset(const FactorGraph& graph);
  void reset(const PairwiseModel& model);

  bool allowed(VarIndex v, int a) const {
    return domain_[static_cast<std::size_t>(offset_[static_cast<std::size_t>(v)] + a)] != 0;
  }
  /// Makes every constraint arc consistent; false when a domain runs empty
  /// (the model has no labelling of non-zero probability).
  bool propagate_all();
  /// Fixes `v` to label `a` and propagates; false on a contradiction (undo to
  /// a mark taken before the call).
  bool assign(VarIndex v, int a);

  /// A point of the trail to undo to.
  std::size_t mark() const { return trail_.size(); }
  /// Restores every label removed since `mark`.
  void undo(std::size_t mark);

 private:
  struct Constraint {
    std::int64_t scope;  // first entry in scope_
    int arity;
    std::int64_t table;  // first entry in allowed_
    std::int64_t size;
  };

  void init_domains(const std::vector<int>& cardinalities);
  void add_constraint(const VarIndex* scope, int arity, const char* allowed, std::size_t size);
  void finish();
  bool remove(VarIndex v, int a);
  // Removes the labels of c's variables without support in c; false when a
  // domain runs empty.
  bool revise(int c);
  bool run_queue();

  std::vector<int> card_;
  std::vector<std::int64_t> offset_;  // of each variable's labels in domain_
  std::vector<char> domain_;
  std::vector<int> size_;  // labels left per variable
  std::vector<Constraint> constraints_;
  std::vector<VarIndex> scope_;
  std::vector<char> allowed_;
  std::vector<std::int64_t> adj_offset_;  // constraints of each variable (CSR)
  std::vector<int> adj_;
  std::vector<std::int64_t> trail_;  // removed (variable label) slots of domain_
  std::vector<int> queue_;
  std::vector<char> queued_;
  std::vector<char> supported_;     // scratch of revise
  std::vector<int> labels_;         // scratch of revise
  std::vector<char> table_;         // scratch of reset
  std::vector<std::int64_t> fill_;  // scratch of finish
};

/// The buffers of breadth_first_order and search_labelling, for a caller that
/// keeps them from one search to the next.
struct LabelSearch {
  std::vector<int> order;
  std::vector<char> queued;
  LabelDomains domains;
  std::vector<int> cand, count, next, labels;
  std::vector<std::size_t> mark;
  std::vector<double> bp;
};

/// Breadth-first order over the variables, each component from its lowest
/// index; `for_each_neighbour(v, f)` calls f(u) for the neighbours of v.
/// The order goes to `order`, `queued` is scratch (both resized).
template <class Neighbours>
void breadth_first_order(int n, Neighbours&& for_each_neighbour, std::vector<int>& order, std::vector<char>& queued) {
  order.clear();
  order.reserve(static_cast<std::size_t>(n));
  queued.assign(static_cast<std::size_t>(n), 0);
  for (int root = 0; root < n; ++root) {
    if (queued[static_cast<std::size_t>(root)]) continue;
    const std::size_t first = order.size();
    order.push_back(root);
    queued[static_cast<std::size_t>(root)] = 1;
    for (std::size_t h = first; h < order.size(); ++h) {
      for_each_neighbour(order[h], [&](int u) {
        if (!queued[static_cast<std::size_t>(u)]) {
          queued[static_cast<std::size_t>(u)] = 1;
          order.push_back(u);
        }
      });
    }
  }
}

template <class Neighbours>
std::vector<int> breadth_first_order(int n, Neighbours&& for_each_neighbour) {
  std::vector<int> order;
  std::vector<char> queued;
  breadth_first_order(n, std::forward<Neighbours>(for_each_neighbour), order, queued);
  return order;
}

/// Label choices a search may make: enough to undo many dead ends, bounded
/// so that it stays linear in the model size.
inline std::int64_t search_budget(int num_variables) { return 64 * static_cast<std::int64_t>(num_variables) + 4096; }

/// What search_labelling found.
struct SearchedLabelling {
  Assignment labels;
  /// Every constraint of the domains holds (non-zero probability).
  bool consistent = false;
};

/// A labelling of non-zero probability by depth-first search with
/// propagation (the MAP decoding of loopy BP, the start of mean field).
/// Variables are fixed in `order`; at each one, `score(v, x, s)` fills s[a]
/// with label a's preference given the labels fixed in x (-1 = free). The
/// labels tried are those `domains` still allows, best score first (ties: the
/// lowest label). A variable left without a label sends the search back to
/// the previous variable's next label, so that ties and zeros that the scores
/// do not show never end in a labelling of probability zero when the search
/// finds one within `budget` label choices. Past the budget, or when no
/// labelling has non-zero probability, the remaining variables take their
/// best-scoring label (consistent = false). The scratch of the search is in
/// `s` (its order and domains are not used); only the labels are allocated.
template <class Score>
SearchedLabelling search_labelling(const std::vector<int>& order, const std::vector<int>& card, int kmax,
                                   LabelDomains& domains, Score&& score, std::int64_t budget, LabelSearch& s) {
  const std::size_t n = order.size();
  const auto km = static_cast<std::size_t>(std::max(1, kmax));
  Assignment x(card.size(), -1);
  std::vector<int>& cand = s.cand;          // candidates of depth d at d * km
  std::vector<int>& count = s.count;        // number of candidates of depth d
  std::vector<int>& next = s.next;          // next candidate to try at depth d
  std::vector<std::size_t>& mark = s.mark;  // trail of the domains before depth d's choice
  std::vector<double>& bp = s.bp;
  std::vector<int>& labels = s.labels;
  cand.resize(n * km);
  count.assign(n, 0);
  next.assign(n, 0);
  mark.assign(n, 0);
  bp.resize(km);
  labels.resize(km);
  const auto best_of = [&](int v) {
    const int k = card[static_cast<std::size_t>(v)];
    int best = 0;
    for (int a = 1; a < k; ++a) {
      if (bp[static_cast<std::size_t>(a)] > bp[static_cast<std::size_t>(best)]) best = a;
    }
    return best;
  };
  bool search = domains.propagate_all();
  bool consistent = true;
  std::int64_t steps = 0;
  std::size_t d = 0;
  bool entered = false;  // candidates of depth d are computed
  while (d < n) {
    const int v = order[d];
    if (!search) {
      consistent = false;
      score(v, x, bp.data());
      x[static_cast<std::size_t>(v)] = best_of(v);
      ++d;
      continue;
    }
    if (!entered) {
      score(v, x, bp.data());
      const int k = card[static_cast<std::size_t>(v)];
      int c = 0;
      for (int a = 0; a < k; ++a) {
        if (domains.allowed(v, a)) labels[static_cast<std::size_t>(c++)] = a;
      }
      // Best score first, ties in label order: a stable insertion sort (the
      // standard stable sort allocates a buffer on every call).
      for (int i = 1; i < c; ++i) {
        const int a = labels[static_cast<std::size_t>(i)];
        int j = i;
        for (; j > 0 &&
               bp[static_cast<std::size_t>(a)] > bp[static_cast<std::size_t>(labels[static_cast<std::size_t>(j - 1)])];
             --j) {
          labels[static_cast<std::size_t>(j)] = labels[static_cast<std::size_t>(j - 1)];
        }
        labels[static_cast<std::size_t>(j)] = a;
      }
      std::copy_n(labels.begin(), c, cand.begin() + static_cast<std::ptrdiff_t>(d * km));
      count[d] = c;
      next[d] = 0;
      mark[d] = domains.mark();
      entered = true;
    }
    if (++steps > budget) {
      // Give up the search here: the rest greedily.
      search = false;
      consistent = false;
      continue;
    }
    bool placed = false;
    while (next[d] < count[d] && !placed) {
      const int a = cand[d * km + static_cast<std::size_t>(next[d]++)];
      if (domains.assign(v, a)) {
        x[static_cast<std::size_t>(v)] = a;
        placed = true;
      } else {
        domains.undo(mark[d]);
      }
    }
    if (placed) {
      ++d;
      entered = false;
      continue;
    }
    domains.undo(mark[d]);
    if (d == 0) {
      // No labelling of non-zero probability: the best labels, greedily.
      search = false;
      consistent = false;
      continue;
    }
    --d;  // back to the previous variable's next candidate
    x[static_cast<std::size_t>(order[d])] = -1;
    domains.undo(mark[d]);
    entered = true;
  }
  return {std::move(x), consistent};
}

/// The same with scratch of its own.
template <class Score>
SearchedLabelling search_labelling(const std::vector<int>& order, const std::vector<int>& card, int kmax,
                                   LabelDomains& domains, Score&& score, std::int64_t budget) {
  LabelSearch s;
  return search_labelling(order, card, kmax, domains, std::forward<Score>(score), budget, s);
}

}  // namespace pgm::detail
