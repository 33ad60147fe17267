#pragma once
// Loopy BP's engine for pairwise models (the fast path of LoopyBp): messages
// on the probability scale, one per edge direction, over exp-tables of the
// edge potentials; cavities from prefix and suffix products. It takes models
// whose every table spans at most 700 in finite log-potentials
// (pairwise_bp_fits); LoopyBp sends the others to the general engine
// (lbp_general_engine.hpp).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "label_domains.hpp"
#include "residual_heap.hpp"
#include "pgm/inference.hpp"
#include "pgm/loopy_bp.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm::detail {

// Everything the pairwise engine allocates, kept by LoopyBp::Workspace from one
// solve to the next.
struct BpBuffers {
  std::vector<std::int64_t> uoff, moff, ioff;
  std::vector<double> phi, table, table_shift;
  std::vector<double> msg, nxt, cand, cav;
  std::vector<int> in, out;
  std::vector<double> prefix, suffix, c, tmp, la, lb;
  ResidualHeap heap;
  LabelSearch search;  // of the MAP decoding
};

/// Whether the engine takes `m`: no table (unary or pairwise) spans more than
/// 700 in finite log-potentials, so that its exp-table stays representable.
bool pairwise_bp_fits(const PairwiseModel& m);

/// Loopy BP on `m` (which pairwise_bp_fits) with the schedule, damping,
/// tolerance, iteration limit and callback of `o`, in the max-product
/// semiring when `max_product`, else sum-product. Variable beliefs, edge
/// beliefs (in m's edge order and table orientation) and, for sum-product,
/// the Bethe log Z (-inf when some belief was a contradiction). The engine
/// works in `buffers` and leaves them there. Does not set `seconds`. The
/// vector of edge beliefs has room for `factor_belief_capacity` entries (at
/// least its size), for a caller that lays them out in a graph's factors.
MarginalResult pairwise_bp_marginals(const PairwiseModel& m, const LoopyBpOptions& o, bool max_product,
                                     BpBuffers& buffers, std::size_t factor_belief_capacity = 0);

/// The same iterations, then the labelling decoded from the final messages
/// (search_labelling over a breadth-first order of the variables, in the
/// search state of `buffers`). Sets neither `energy` nor `seconds`.
MapResult pairwise_bp_map(const PairwiseModel& m, const LoopyBpOptions& o, bool max_product, BpBuffers& buffers);

}  // namespace pgm::detail
