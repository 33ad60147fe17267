#pragma once
// Loopy BP's engine for any factor graph, in the log domain: one
// factor-to-variable message per (factor, scope position); the
// variable-to-factor messages are cavities of the per-variable sums of the
// incoming messages. LoopyBp uses it for graphs with factors of arity above
// 2, for pairwise tables the pairwise engine does not take
// (lbp_pairwise_engine.hpp) and when Options::pairwise_fast_path is off.

#include "pgm/factor_graph.hpp"
#include "pgm/inference.hpp"
#include "pgm/loopy_bp.hpp"

namespace pgm::detail {

/// Loopy BP on `g` with the schedule, damping, tolerance, iteration limit and
/// callback of `o`, in the max-product semiring when `max_product`, else
/// sum-product. Variable beliefs, factor beliefs (in g's factor and table
/// order) and, for sum-product, the Bethe log Z (-inf when some belief was a
/// contradiction). Does not set `seconds`.
MarginalResult general_bp_marginals(const FactorGraph& g, const LoopyBpOptions& o, bool max_product);

/// The same iterations, then the labelling decoded from the final messages
/// (search_labelling over a breadth-first order of the variables). Sets
/// neither `energy` nor `seconds`.
MapResult general_bp_map(const FactorGraph& g, const LoopyBpOptions& o, bool max_product);

}  // namespace pgm::detail
