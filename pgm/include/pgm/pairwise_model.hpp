#pragma once
// The fast path for pairwise models: a flat, contiguous view of a factor graph
// whose factors have arity at most two. Most CRFs of this library are
// pairwise, and the pairwise algorithms (ICM, belief propagation, TRW-S, graph
// cuts) run on this view rather than on generic tables.
//
// A model comes from a FactorGraph (from()) or is built directly, reusing its
// storage from one model to the next:
//   m.reset(cardinalities);             // unaries zeroed, no edges
//   m.mutable_unary(v)[a] = ...;        // for every variable
//   auto t = m.add_edge(i, j);          // for every edge: fill t[a + K_i * b]
//   m.finalize();                       // incidence lists; the model is usable
// Once the vectors have grown to a model's size, building a model of at most
// that size allocates nothing.
//
// Storage, per edge of K_i x K_j labels: its table and the transpose
// (2 K_i K_j doubles), a 16-byte Edge and two 16-byte Incidence records; per
// variable: its cardinality, unary table, two offsets and finalize()'s
// scratch. At K = 2 that is 112 bytes per edge and 44 per variable (134 bytes
// per edge on a large grid, bench/pgm/pairwise_memory_benchmark.cpp).

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "pgm/factor_graph.hpp"

namespace pgm {

class PairwiseModel {
 public:
  /// One undirected edge with its table: entry (a, b) for labels a of `i` and
  /// b of `j` is at `pairwise()[offset + a + cardinality(i) * b]`, and the
  /// transposed table (oriented from j: entry (b, a) at
  /// `offset + K_i K_j + b + cardinality(j) * a`) follows it. Offsets are
  /// even: offset / 2 is where the table would start in an array holding
  /// every table once, in edge order.
  struct Edge {
    VarIndex i;
    VarIndex j;
    std::int64_t offset;
  };
  /// An edge as seen from one of its endpoints (16 bytes; `edge` and
  /// `is_first` are bit-fields, read them by value).
  struct Incidence {
    std::int32_t edge : 31;  // index into edges()
    bool is_first : 1;       // true when the variable is edge.i
    VarIndex other;          // the other endpoint
    /// Offset of the edge's table oriented from this endpoint v: entry (a, b)
    /// for label a of v and b of `other` is at
    /// `oriented_pairwise()[table + a + cardinality(v) * b]`, so the
    /// log-potentials of all labels of v against one label of `other` are
    /// contiguous whichever endpoint v is.
    std::int64_t table;
  };
  /// Most edges a model can have (Incidence::edge has 31 bits).
  static constexpr std::int64_t kMaxEdges = (std::int64_t{1} << 30) - 1;

  PairwiseModel() = default;

  /// Flattens `graph`. Unary factors of one variable are summed, and so are
  /// pairwise factors on the same unordered pair (oriented as first added);
  /// constant (arity-0) factors go into constant(). Throws ModelError when a
  /// factor has arity above two, naming the factor.
  static PairwiseModel from(const FactorGraph& graph);
  /// As from(graph), for the pairwise-only algorithm `method`: the error names
  /// the method, the first factor of arity above two and its variables, and
  /// the methods that take any factor graph.
  static PairwiseModel from(const FactorGraph& graph, std::string_view method);
  /// Makes this model what from(graph) (from(graph, method) when `method` is
  /// not empty) returns, bit for bit, in the storage this model already has:
  /// once its vectors have grown to a graph's size, refilling from a graph of
  /// at most that size allocates nothing. On a ModelError the model is
  /// unusable until the next successful assign or reset and finalize.
  void assign(const FactorGraph& graph, std::string_view method = {});

  /// Starts a new model with these cardinalities (each >= 1, ModelError
  /// otherwise naming the variable): unary tables zeroed, no edges, constant
  /// 0. Keeps the capacity of every vector. The model is unusable (only the
  /// builder calls below and the cardinality accessors are valid) until
  /// finalize().
  void reset(std::span<const int> cardinalities);
  /// Optional, after reset(): room for `edges` edges of `table_entries` table
  /// entries in all (the sum of K_i K_j), so that adding them does not regrow
  /// the storage on the way (a regrowth holds the old and the new block at
  /// once). from() reserves what the graph needs.
  void reserve(std::int64_t edges, std::int64_t table_entries);
  /// Unary log-potentials of `v` to fill (cardinality(v) entries, zero after
  /// reset; add to them to sum several unary terms). Valid until the next
  /// reset. Throws ModelError when v is out of range.
  std::span<double> mutable_unary(VarIndex v);
  /// Appends the edge (i, j) and returns its table to fill, zeroed: entry
  /// (a of i, b of j) at a + cardinality(i) * b. Valid until the next
  /// add_edge, finalize or reset. Throws ModelError unless i != j and both are
  /// in range, or when the model has kMaxEdges edges already. Several edges on
  /// one unordered pair are summed by finalize() into the first of them (in
  /// its orientation, in the order added), as from() sums parallel factors.
  std::span<double> add_edge(VarIndex i, VarIndex j);
  /// Adds `c` to constant().
  void add_constant(double c) { constant_ += c; }
  /// Merges parallel edges, checks every log-potential (ModelError naming the
  /// variable or edge on NaN or +infinity) and builds the incidence lists and
  /// oriented tables. Afterwards the model equals, bit for bit and in the same
  /// edge order, what from() gives for a FactorGraph with the same factors:
  /// unaries of a variable summed, then the edges in their order of addition.
  void finalize();

  /// The same model as a FactorGraph: one unary factor per variable (in
  /// variable order), then one pairwise factor per edge (in edge order, scope
  /// (i, j)), then one constant factor when constant() is not 0. For the
  /// methods without a pairwise path. from() of it gives this model back.
  FactorGraph to_factor_graph() const;

  int num_variables() const { return static_cast<int>(cardinality_.size()); }
  int num_edges() const { return static_cast<int>(edges_.size()); }
  int cardinality(VarIndex v) const { return cardinality_[static_cast<std::size_t>(v)]; }
  const std::vector<int>& cardinalities() const { return cardinality_; }
  int max_cardinality() const { return max_cardinality_; }

  /// Summed unary log-potentials of `v` (cardinality(v) entries).
  std::span<const double> unary(VarIndex v) const {
    const auto b = static_cast<std::size_t>(unary_offset_[static_cast<std::size_t>(v)]);
    return {unary_.data() + b, static_cast<std::size_t>(cardinality(v))};
  }
  const std::vector<Edge>& edges() const { return edges_; }
  /// Every edge table, each followed by its transpose (see Edge): the table of
  /// edge e (oriented from e.i) at `e.offset`, the transpose (oriented from
  /// e.j) right after it. The size is twice the total of the table sizes.
  const std::vector<double>& pairwise() const { return tables_; }
  /// The same array as pairwise(), addressed through Incidence::table.
  const std::vector<double>& oriented_pairwise() const { return tables_; }
  /// Log-potential of edge `e` at labels (a of edge.i, b of edge.j).
  double edge_value(int e, int a, int b) const {
    const Edge& ed = edges_[static_cast<std::size_t>(e)];
    return tables_[static_cast<std::size_t>(ed.offset + a + cardinality(ed.i) * b)];
  }
  /// Edges incident to `v` (CSR, in edge order).
  std::span<const Incidence> incident(VarIndex v) const {
    const auto b = static_cast<std::size_t>(adj_offset_[static_cast<std::size_t>(v)]);
    const auto e = static_cast<std::size_t>(adj_offset_[static_cast<std::size_t>(v) + 1]);
    return {adj_.data() + b, e - b};
  }
  /// Sum of the constant factors.
  double constant() const { return constant_; }

  /// Log-score of a full assignment (same value as FactorGraph::log_score).
  double log_score(const Assignment& a) const;
  double energy(const Assignment& a) const { return -log_score(a); }

 private:
  void check_values() const;
  void build_incidence();
  /// Sums parallel edges into the first one on their pair; returns whether
  /// there were any (after check_values() when check_first).
  bool merge_parallel_edges(bool check_first);

  std::vector<int> cardinality_;
  int max_cardinality_ = 0;
  std::vector<std::int64_t> unary_offset_;
  std::vector<double> unary_;
  std::vector<Edge> edges_;
  std::vector<double> tables_;
  std::vector<std::int64_t> adj_offset_;
  std::vector<Incidence> adj_;
  double constant_ = 0.0;
  // Scratch of finalize(): per variable, the last variable whose incidences
  // were scanned when this one was seen, and the edge it was seen on.
  std::vector<std::int32_t> seen_by_, seen_edge_;
  std::vector<std::int32_t> merged_into_;  // per added edge, the edge it is summed into
};

static_assert(sizeof(PairwiseModel::Incidence) == 16);

}  // namespace pgm
