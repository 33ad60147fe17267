#pragma once
// Log-linear CRF models with node and edge types (paper, Section 4.3.1,
// Eqs. 2, 3 and 7).
//
// Sign convention: a score is a log-potential. The unary score of class l at
// node i and the pairwise score of classes (l1, l2) on an edge are added to
// the log-score of an assignment; the energy of the paper (Eq. 5) is minus
// that sum, so P(Y | X) = exp(score(Y)) / Z = exp(-energy(Y)) / Z (Eq. 4).
//
// Weights live in one flat vector (parameters()) so that an optimiser can
// work on it directly; typed views give the weights of one node type or of
// one edge feature. The model knows nothing about training.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pgm/factor_graph.hpp"

namespace pgm {

/// How a local recogniser's confidence vector c_i enters the unary score of
/// class l at node i (f = the standardised features, plus the bias if any).
enum class UnaryMode {
  kLinear,              // w_l . f(x_i)                 (Eq. 2; confidences ignored)
  kConfidenceScaled,    // c_i(l) * (w_l . f(x_i))      (Eq. 7)
  kConfidencePrior,     // w_l . f(x_i) + log c_i(l)    (confidence as a fixed prior)
  kConfidenceFeatures,  // w_l . [f(x_i), log c_i]     (the K log-confidences join the features:
                        //  a K x K block of learnt weights says how far each class's score
                        //  follows each output of the recogniser)
};

/// How the K1 x K2 weight matrix theta_f of one edge feature f is
/// parametrised (Eq. 3: theta_{l1,l2} . g(x_i, x_j), one matrix per feature).
enum class TieKind {
  kFull,       // K1 * K2 free weights
  kSymmetric,  // theta_f(a, b) = theta_f(b, a); K (K + 1) / 2 weights; needs K1 == K2
  kTranspose,  // theta_f = theta_s^T for another feature s of the same edge type; no weights
  kDiagonal,   // theta_f(a, a) free, off-diagonal entries 0; K weights; needs K1 == K2
  kPotts,      // theta_f(a, a) = w_f for every a, off-diagonal entries 0; one weight; needs K1 == K2.
               // How the feature changes the odds that the two ends share their class: the
               // identifiable part of a matrix that does not depend on the classes.
};

struct WeightTie {
  TieKind kind = TieKind::kFull;
  /// For kTranspose: index (in the edge type's effective features, see
  /// EdgeType) of the feature whose matrix this one is the transpose of. That
  /// feature must not itself be a transpose. Ignored otherwise.
  int source = -1;
};

/// One kind of node: its classes (labels) and its unary features.
struct NodeType {
  std::string name;
  std::vector<std::string> classes;   // label l is classes[l]; at least one
  std::vector<std::string> features;  // names of the feature columns a CrfNode carries
  /// Adds a constant feature 1 after the given features (named "bias"), so a
  /// class prior is learnt without the user adding a column of ones. It is not
  /// standardised.
  bool bias = false;
  UnaryMode unary_mode = UnaryMode::kLinear;
  /// kConfidencePrior and kConfidenceFeatures: confidences below this value
  /// count as this value, so a zero confidence gives a large finite penalty
  /// log(floor), never -inf or NaN. In (0, 1].
  double confidence_floor = 1e-6;

  int num_classes() const { return static_cast<int>(classes.size()); }
  /// Features the weights act on: the given ones, the bias if enabled, and
  /// with kConfidenceFeatures the K log-confidences (0, log 1, for a node
  /// without confidences).
  int num_effective_features() const {
    return static_cast<int>(features.size()) + (bias ? 1 : 0) +
           (unary_mode == UnaryMode::kConfidenceFeatures ? num_classes() : 0);
  }
  /// Name of effective feature f ("bias", "log_confidence:<class>").
  std::string feature_name(int f) const;

  bool operator==(const NodeType&) const = default;
};

/// One kind of edge: the node types at its two ends (in order: the first
/// endpoint of a CrfEdge has node type `first`), its pairwise features and a
/// tie per feature.
struct EdgeType {
  std::string name;
  int first = 0;                      // node type index of the first endpoint
  int second = 0;                     // node type index of the second endpoint
  std::vector<std::string> features;  // names of the feature columns a CrfEdge carries
  /// Adds a constant feature 1 after the given features (named "bias"); it
  /// models the co-occurrence of class pairs (paper, Table 3). Not standardised.
  bool bias = false;
  /// One tie per effective feature (features, then the bias); an empty vector
  /// means kFull for every feature.
  std::vector<WeightTie> ties;

  int num_effective_features() const { return static_cast<int>(features.size()) + (bias ? 1 : 0); }
  /// Name of effective feature f ("bias" for the appended bias).
  std::string feature_name(int f) const;
  /// Tie of effective feature f (kFull when ties is empty).
  WeightTie tie(int f) const;
};

/// Per-feature affine map x -> (x - mean) / scale, learnt from training data.
/// Empty vectors mean the identity.
struct Standardization {
  std::vector<double> mean;
  std::vector<double> scale;  // > 0

  bool empty() const { return mean.empty(); }
  double apply(std::size_t feature, double x) const { return mean.empty() ? x : (x - mean[feature]) / scale[feature]; }
  bool operator==(const Standardization&) const = default;
};

class CrfModel {
 public:
  CrfModel() = default;
  /// Checks the types (at least one class per node type, endpoint indices in
  /// range, one tie per effective feature when ties are given, tie
  /// preconditions) and allocates zero weights. Throws ModelError naming the
  /// bad type or feature.
  CrfModel(std::vector<NodeType> node_types, std::vector<EdgeType> edge_types);

  const std::vector<NodeType>& node_types() const { return node_types_; }
  const std::vector<EdgeType>& edge_types() const { return edge_types_; }
  const NodeType& node_type(int t) const { return node_types_[static_cast<std::size_t>(t)]; }
  const EdgeType& edge_type(int e) const { return edge_types_[static_cast<std::size_t>(e)]; }
  int num_node_types() const { return static_cast<int>(node_types_.size()); }
  int num_edge_types() const { return static_cast<int>(edge_types_.size()); }
  /// Index of the node / edge type with this name, or -1.
  int find_node_type(const std::string& name) const;
  int find_edge_type(const std::string& name) const;

  /// All free weights: node types in order (each a class-major K x F block:
  /// weight of class l and effective feature f at l * F + f), then edge types
  /// in order (each feature in order, its free weights as described at
  /// edge_parameter_index()).
  std::span<const double> parameters() const { return parameters_; }
  std::span<double> parameters() { return parameters_; }
  int num_parameters() const { return static_cast<int>(parameters_.size()); }
  /// Replaces all weights; throws ModelError on a size mismatch or a
  /// non-finite weight.
  void set_parameters(std::span<const double> w);
  /// Number of weights of node types / of edge types.
  int num_node_parameters() const { return edge_offset_.empty() ? num_parameters() : edge_offset_.front(); }
  int num_edge_parameters() const { return num_parameters() - num_node_parameters(); }

  /// First parameter of node type t's block.
  int node_offset(int t) const { return node_offset_[static_cast<std::size_t>(t)]; }
  /// Unary weights of node type t: row l is w_l (K x F).
  Eigen::MatrixXd unary_weights(int t) const;
  /// Dense K1 x K2 matrix theta_f of effective feature f of edge type e, ties applied.
  Eigen::MatrixXd pairwise_weights(int e, int f) const;

  /// Where entry (a, b) of theta_f of edge type e lives in parameters(), or -1
  /// for a structural zero (off-diagonal of a diagonal tie). The table is
  /// indexed [(a + K1 * b) * F + f]. Full: one weight per (a, b), row-major
  /// in a. Symmetric: one weight per a <= b, in the order (0,0), (0,1), ...,
  /// (0,K-1), (1,1), ... Diagonal: K weights. Potts: one weight shared by
  /// every (a, a). Transpose: the source's entry (b, a).
  std::span<const int> edge_parameter_index(int e) const { return edge_index_[static_cast<std::size_t>(e)]; }

  /// Expands the tied weights `w` (a full parameter vector) of edge type e to
  /// the dense table dense[(a + K1 * b) * F + f] (K1 * K2 * F entries).
  void expand_edge_weights(int e, std::span<const double> w, std::span<double> dense) const;
  /// Adds a gradient with respect to the dense table of edge type e (same
  /// layout) into the gradient with respect to the free weights.
  void fold_edge_gradient(int e, std::span<const double> dense, std::span<double> grad) const;

  /// Feature standardisation of node type t / edge type e (identity when empty).
  const Standardization& node_standardization(int t) const { return node_std_[static_cast<std::size_t>(t)]; }
  const Standardization& edge_standardization(int e) const { return edge_std_[static_cast<std::size_t>(e)]; }
  /// Sets a standardisation; throws ModelError unless it is empty or has one
  /// finite mean and one positive finite scale per given (non-bias) feature.
  void set_node_standardization(int t, Standardization s);
  void set_edge_standardization(int e, Standardization s);

  /// Effective (standardised, bias appended) features of a node of type t
  /// from its raw feature columns; `out` has num_effective_features() entries.
  /// With kConfidenceFeatures the node's confidence vector (empty: none, all
  /// ones; otherwise K entries) gives the last K, log max(c, floor).
  void node_features(int t, std::span<const double> raw, std::span<const double> confidence,
                     std::span<double> out) const;
  void node_features(int t, std::span<const double> raw, std::span<double> out) const {
    node_features(t, raw, {}, out);
  }
  void edge_features(int e, std::span<const double> raw, std::span<double> out) const;

  /// Unary log-potentials of a node of type t (K entries), from its effective
  /// features and its confidence vector (empty: no confidence, treated as all
  /// ones; otherwise K entries).
  void unary_scores(int t, std::span<const double> effective_features, std::span<const double> confidence,
                    std::span<double> out) const;

  bool operator==(const CrfModel& other) const;

 private:
  void build_layout();

  std::vector<NodeType> node_types_;
  std::vector<EdgeType> edge_types_;
  std::vector<int> node_offset_;
  std::vector<int> edge_offset_;
  std::vector<std::vector<int>> edge_index_;
  std::vector<double> parameters_;
  std::vector<Standardization> node_std_;
  std::vector<Standardization> edge_std_;
};

/// Command-line and file names: "linear", "confidence_scaled", "confidence_prior",
/// "confidence_features".
std::string to_string(UnaryMode m);
/// Throws ModelError listing the known names.
UnaryMode parse_unary_mode(const std::string& name);
/// Every unary mode's name, in enum order.
std::vector<std::string_view> unary_mode_names();
/// "full", "symmetric", "transpose", "diagonal", "potts".
std::string to_string(TieKind k);
TieKind parse_tie_kind(const std::string& name);

}  // namespace pgm
