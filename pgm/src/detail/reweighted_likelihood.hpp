#pragma once
// The likelihood with log Z and the marginals of reweighted sum-product BP
// (reweighted_bp.hpp), what the Bethe (rho = 1) and the tree-reweighted
// (rho from spanning trees) objectives share:
//
//   loss_g(w) = A_g(w) - s_g(y*; w),   d loss_g / dw = E_mu[phi] - phi(y*)
//
// Without clamping A_g is F_rho at BP's fixed point and mu the beliefs there
// (the stationarity of F_rho in mu makes E_mu[phi] its gradient). With
// ObjectiveOptions::bp_clamped_variables = c > 0, up to c variables of each
// graph's loops are clamped (Weller and Jebara 2014; Weller and Domke 2016):
// for every joint label x_C of the clamped set C, BP runs on the rest of the
// graph with the clamped labels folded into its unaries, giving A(x_C), and
//
//   A_g = log sum_{x_C} exp A(x_C),   mu = sum_{x_C} pi(x_C) mu^{x_C},   pi = softmax(A)
//
// (mu^{x_C} puts the clamped variables at x_C). Each A(x_C) is an upper bound
// on log Z(x_C) for TRW and convex in the weights, so A_g is too; where the
// rest is a forest A(x_C) is exact. The rho of TRW are those of the rest of
// the graph.
//
// The final messages of every graph (and clamped label) are kept and, with
// ObjectiveOptions::bp_warm_start, start the next run: along an optimiser's
// path consecutive weights are close, and so are the fixed points. Each
// graph's messages are read and written only by the worker that evaluates
// the graph's block, and which worker that is does not change what it
// computes, so results stay bit-identical for any thread count; they depend
// on the evaluations before (through the start messages) only as far as BP's
// convergence tolerance allows.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "graph_objective.hpp"
#include "reweighted_bp.hpp"

namespace pgm::detail {

/// The appearance weight rho_e in (0, 1] of each edge of a graph of
/// `num_nodes` nodes with edges (first[e], second[e]).
using EdgeAppearance =
    std::function<std::vector<double>(int num_nodes, std::span<const int> first, std::span<const int> second)>;

/// Up to `max_clamped` nodes whose removal breaks the graph's cycles: while
/// some remain and the budget lasts, the node of largest degree in the
/// 2-core of what is left (ties: the lowest index). Empty for a forest.
std::vector<int> loop_clamping_set(int num_nodes, std::span<const int> first, std::span<const int> second,
                                   int max_clamped);

class ReweightedLikelihood final : public GraphObjective {
 public:
  /// `name` appears in errors; class weights are rejected (OptionsError).
  ReweightedLikelihood(const CrfModel& model, std::span<const LabelledCrfGraph> graphs, const ObjectiveOptions& options,
                       std::string name, const EdgeAppearance& appearance);

 private:
  // One graph: the clamped nodes, BP on the rest, and where each part of the
  // rest's potentials comes from.
  struct Clamping {
    std::vector<int> clamped;               // graph nodes
    std::vector<int> rest;                  // graph node of each node of the rest
    std::vector<int> rest_edges;            // graph edge of each edge of the rest
    std::vector<int> boundary_edges;        // graph edges with exactly one clamped end
    std::vector<int> clamped_edges;         // graph edges with both ends clamped
    std::vector<int> position;              // per graph node: index in clamped, or -1
    std::vector<int> rest_index;            // per graph node: index in rest, or -1
    std::vector<std::int64_t> rest_offset;  // per graph node: offset of its entries in the rest's unary layout, or -1
    std::int64_t configurations = 1;        // product of the clamped nodes' class counts
    std::int64_t rest_unary_size = 0;
    std::int64_t rest_pairwise_size = 0;
    std::unique_ptr<ReweightedBp> bp;  // on the rest
  };

  double graph_loss(int g, const GraphScores& scores, std::span<double> gradient) const override;

  std::vector<Clamping> clamping_;            // per graph
  std::vector<std::int64_t> message_offset_;  // G + 1, into messages_; a graph's configurations one after another
  mutable std::vector<double> messages_;      // every graph's last messages (log domain)
};

}  // namespace pgm::detail
