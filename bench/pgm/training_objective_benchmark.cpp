// One evaluation (value + gradient) of each training objective on
// scene-graph-like graphs: 10 to 20 objects scattered on a 1 m x 1 m table,
// an edge between objects closer than 0.25 m (about 3 neighbours per object
// at 20 objects), 5 classes, 4 node features, 3 edge features plus the edge
// bias. items_per_second is graphs per second (one thread), so
// 1e6 / items_per_second is the time per graph and evaluation in
// microseconds. largest_clique_states is the largest junction-tree clique
// over the graphs, mean_largest_clique_states the mean over the graphs of
// each one's largest clique (what the exact objectives pay for).
//
// Bethe and TRW run with their default options (one clamped variable per
// graph) but from uniform messages at every evaluation (bp_warm_start
// false): repeating the same weights would otherwise find the messages at
// their fixed point already. The *_WarmStart variants alternate between two
// weight vectors 1 % apart, like consecutive points of an optimiser's path,
// and keep the warm start; the *_Unclamped ones clamp nothing.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "crf_bench_data.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/training_objective.hpp"

namespace {

constexpr int kGraphs = 64;

pgm_bench::SceneShape scene_shape(int nodes) {
  pgm_bench::SceneShape shape;
  shape.classes = 5;
  shape.node_features = 4;
  shape.edge_features = 3;
  shape.edge_bias = true;
  shape.nodes = nodes;
  shape.context_range = 0.25;
  shape.gibbs_sweeps = 5;  // labels need not be well mixed to time the objective
  return shape;
}

struct Variant {
  int clamped = 1;
  bool warm_start = false;
};

void run(benchmark::State& state, pgm::ObjectiveKind kind, Variant variant = {}) {
  const int nodes = static_cast<int>(state.range(0));
  const pgm_bench::SceneShape shape = scene_shape(nodes);
  const auto data = pgm_bench::make_scenes(shape, kGraphs, 11);
  pgm::CrfModel model = pgm_bench::shape_model(shape);
  pgm::fit_standardization(model, data);
  {
    // Small random weights, so that marginals and MAP are not trivial.
    std::vector<double> w(static_cast<std::size_t>(model.num_parameters()));
    for (std::size_t k = 0; k < w.size(); ++k) w[k] = 0.05 * static_cast<double>(static_cast<int>(k % 7) - 3);
    model.set_parameters(w);
  }
  pgm::ObjectiveOptions o;
  o.kind = kind;
  o.num_threads = 1;
  o.bp_clamped_variables = variant.clamped;
  o.bp_warm_start = variant.warm_start;
  const std::unique_ptr<pgm::TrainingObjective> objective = pgm::make_objective(model, data, o);
  const std::vector<double> w(model.parameters().begin(), model.parameters().end());
  std::vector<double> w2 = w;
  for (double& x : w2) x *= 1.01;
  std::vector<double> grad(w.size());
  bool second = false;
  for (auto _ : state) {
    benchmark::DoNotOptimize(objective->evaluate(second ? w2 : w, grad));
    benchmark::ClobberMemory();
    second = variant.warm_start && !second;
  }
  std::size_t edges = 0;
  double largest = 0.0;
  double mean_largest = 0.0;
  for (const auto& g : data) {
    edges += g.graph.edges.size();
    const auto states =
        static_cast<double>(pgm::JunctionTree().structure(pgm::instantiate(model, g.graph)).largest_clique_states);
    largest = std::max(largest, states);
    mean_largest += states / kGraphs;
  }
  state.SetItemsProcessed(state.iterations() * kGraphs);
  state.SetComplexityN(nodes);
  state.counters["edges_per_graph"] = static_cast<double>(edges) / kGraphs;
  state.counters["largest_clique_states"] = largest;
  state.counters["mean_largest_clique_states"] = mean_largest;
  state.counters["weights"] = static_cast<double>(objective->num_parameters());
}

void BM_PseudoLikelihood(benchmark::State& state) { run(state, pgm::ObjectiveKind::kPseudoLikelihood); }
void BM_Likelihood(benchmark::State& state) { run(state, pgm::ObjectiveKind::kLikelihood); }
void BM_Bethe(benchmark::State& state) { run(state, pgm::ObjectiveKind::kBethe); }
void BM_Bethe_Unclamped(benchmark::State& state) { run(state, pgm::ObjectiveKind::kBethe, {0, false}); }
void BM_Bethe_WarmStart(benchmark::State& state) { run(state, pgm::ObjectiveKind::kBethe, {1, true}); }
void BM_Trw(benchmark::State& state) { run(state, pgm::ObjectiveKind::kTrw); }
void BM_Trw_Unclamped(benchmark::State& state) { run(state, pgm::ObjectiveKind::kTrw, {0, false}); }
void BM_Trw_WarmStart(benchmark::State& state) { run(state, pgm::ObjectiveKind::kTrw, {1, true}); }
void BM_MaxMargin(benchmark::State& state) { run(state, pgm::ObjectiveKind::kMaxMargin); }

BENCHMARK(BM_PseudoLikelihood)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Likelihood)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Bethe)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Bethe_Unclamped)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Bethe_WarmStart)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Trw)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Trw_Unclamped)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Trw_WarmStart)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MaxMargin)->DenseRange(10, 20, 5)->Unit(benchmark::kMicrosecond);

}  // namespace
