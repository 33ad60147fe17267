#pragma once
// The training objectives of a CRF model over a labelled dataset, behind one
// interface: value and analytic gradient with respect to the model's free
// weights. Objectives know nothing about optimisers (crf_trainer.hpp).
//
// Every objective has the form
//
//   J(w) = (1/G) sum_g loss_g(w) + (l2_node / 2) |w_node|^2 + (l2_edge / 2) |w_edge|^2
//
// over the G training graphs; loss_g is what the kind below names. Node terms
// are multiplied by the class weight of the node's true class when class
// weights are given. docs/pgm/training.md gives each loss and its gradient.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/inference.hpp"

namespace pgm {

enum class ObjectiveKind {
  /// -sum_i log P(y_i | y_N(i), x): each node given its neighbours' true
  /// labels (Besag). Cheap, consistent, but fits the conditionals, not the MAP.
  kPseudoLikelihood,
  /// -log P(y | x), exact: log Z and the marginals from the junction tree.
  /// Needs every graph's cliques to fit ObjectiveOptions::max_clique_states.
  kLikelihood,
  /// -log P(y | x) with log Z and the marginals of loopy belief propagation
  /// (the Bethe approximation), by default with one variable of each loopy
  /// graph clamped (bp_clamped_variables); for graphs too wide for the
  /// junction tree.
  kBethe,
  /// -log P(y | x) with log Z replaced by the tree-reweighted upper bound
  /// (Wainwright, Jaakkola and Willsky 2005) over the uniform distribution of
  /// each graph's spanning trees, and the marginals by the TRW beliefs, by
  /// default with one variable of each loopy graph clamped. An upper bound on
  /// the likelihood loss, convex in the weights; exact on trees and forests;
  /// no width limit.
  kTrw,
  /// Structured hinge loss max_y [Delta(y, y*) + s(y) - s(y*)] with the Hamming
  /// loss Delta, the loss-augmented MAP found by the library's own solver.
  /// Not differentiable: the gradient returned is a subgradient.
  kMaxMargin,
};

/// "pseudo-likelihood", "likelihood", "bethe", "trw", "max-margin".
std::string to_string(ObjectiveKind k);
/// Throws OptionsError listing the known names.
ObjectiveKind parse_objective_kind(std::string_view name);
/// Every kind, in the order above.
std::span<const ObjectiveKind> objective_kinds();

struct ObjectiveOptions {
  ObjectiveKind kind = ObjectiveKind::kPseudoLikelihood;
  /// L2 strength on node-type (unary) weights, >= 0.
  double l2_node = 1e-3;
  /// L2 strength on edge-type (pairwise) weights, >= 0.
  double l2_edge = 1e-3;
  /// Empty: every node counts once. Otherwise one vector per node type of
  /// the model, each with one finite positive weight per class; node i's
  /// term is multiplied by the weight of its true class. kMaxMargin: each
  /// wrong node counts with that weight in the Hamming loss. kLikelihood,
  /// kBethe and kTrw reject class weights (OptionsError): their loss has no
  /// node terms.
  std::vector<std::vector<double>> class_weights;
  /// Worker threads for an evaluation; 0 = std::thread::hardware_concurrency().
  /// The result does not depend on it (bit for bit).
  int num_threads = 0;
  /// kBethe, kTrw: message-passing sweeps at most per graph and evaluation
  /// (>= 1), and the convergence tolerance (largest change of a normalised
  /// message entry in a sweep, > 0).
  int bp_max_iterations = 200;
  double bp_tolerance = 1e-8;
  /// kBethe, kTrw: weight of the old message in each update, in [0, 1): the
  /// new log message is (1 - d) times the computed one plus d times the old
  /// one (geometric damping); 0 is undamped.
  double bp_damping = 0.0;
  /// kBethe, kTrw: start each graph's message passing from its messages at
  /// the end of the previous evaluation (uniform messages at the first). The
  /// objective then keeps state between evaluations: its value depends on
  /// the evaluations before only within bp_tolerance (where BP converges),
  /// never on the thread count. False: every run starts from uniform
  /// messages and evaluate() is a function of w alone.
  bool bp_warm_start = true;
  /// kBethe, kTrw: variables of each graph's loops clamped (conditioned on),
  /// in [0, 16]. For every joint label of the clamped variables message
  /// passing runs on the rest of the graph and the log-partition estimates
  /// are summed: a tighter estimate (for kTrw still an upper bound, and still
  /// convex) at the price of prod_c K_c runs per graph. Chosen greedily from
  /// the structure: the node of largest degree within the 2-core of what is
  /// left, until the rest is a forest (where the estimate is exact) or the
  /// budget is spent. 0: no clamping. More than 2^16 joint labels in one
  /// graph is an OptionsError naming the graph. With bp_warm_start the
  /// messages of every joint label are kept: prod_c K_c times
  /// sum_edges (K_i + K_j) doubles per graph.
  int bp_clamped_variables = 1;
  /// kLikelihood, and kMaxMargin with the junction tree: the largest clique
  /// (in joint states) a training graph's junction tree may have, > 0. Checked
  /// once per graph when the objective is built.
  std::uint64_t max_clique_states = std::uint64_t{1} << 20;
  /// kMaxMargin: the solver of the loss-augmented MAP (a method name of
  /// methods.hpp; exact methods give the true hinge loss).
  std::string loss_augmented_method = "junction-tree";

  /// Throws OptionsError naming the bad field.
  void validate() const;
};

/// The name the pseudo-likelihood objective's options had before there were
/// other objectives.
using PseudoLikelihoodOptions = ObjectiveOptions;

/// Class weights inversely proportional to class frequency in `graphs`
/// (weight = total nodes of the type / (K * count of the class); 1 for an
/// absent class), one vector per node type of `model`.
std::vector<std::vector<double>> inverse_frequency_class_weights(const CrfModel& model,
                                                                 std::span<const LabelledCrfGraph> graphs);

class TrainingObjective {
 public:
  virtual ~TrainingObjective() = default;
  virtual int num_parameters() const = 0;
  virtual int num_graphs() const = 0;
  /// False when evaluate() returns a subgradient (max-margin); the trainer
  /// then uses a subgradient method instead of a quasi-Newton one.
  virtual bool smooth() const { return true; }
  /// J(w); when `gradient` is non-empty (num_parameters() entries) it
  /// receives dJ/dw (a subgradient when !smooth()). `w` has
  /// num_parameters() entries. Not to be called concurrently on one object
  /// (kBethe and kTrw keep each graph's messages between calls); every call
  /// uses ObjectiveOptions::num_threads workers itself.
  virtual double evaluate(std::span<const double> w, std::span<double> gradient = {}) const = 0;
};

/// The objective `options.kind` bound to the model's structure (types, ties,
/// standardisation, weight layout) and to `graphs` (model type indices).
/// Keeps no reference to either. Throws ModelError for an empty or invalid
/// training set (naming the graph), OptionsError for bad options.
std::unique_ptr<TrainingObjective> make_objective(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                  const ObjectiveOptions& options);

}  // namespace pgm
