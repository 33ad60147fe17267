// Building the pgm::CrfGraph of a scene (Table 2 nodes, Table 3 edges within
// the context range) into a reused graph, as the anchoring pipeline does per frame.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "anchoring/scene_features.hpp"

namespace {

void BM_BuildSceneGraph(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const features::Table table =
      features::Table::from_polygon({{0, 0}, {2.0, 0}, {2.0, 0.8}, {0.8, 0.8}, {0.8, 1.6}, {0, 1.6}}, 0.72);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> x(0.05, 1.95);
  std::uniform_real_distribution<double> y(0.05, 0.75);
  std::uniform_real_distribution<double> side(0.02, 0.5);
  std::vector<features::OrientedBox> boxes(static_cast<std::size_t>(n));
  for (auto& b : boxes) {
    b.size = {side(rng), side(rng), side(rng)};
    b.center = {x(rng), y(rng), 0.72 + b.size.z() / 2};
  }
  anchoring::SceneFeatureOptions options;
  options.context_range = static_cast<double>(state.range(1)) / 100.0;
  pgm::CrfGraph graph;
  for (auto _ : state) {
    anchoring::build_scene_graph(table, boxes, {}, options, graph);
    benchmark::DoNotOptimize(graph.edges.data());
  }
  state.counters["edges"] = static_cast<double>(graph.edges.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BuildSceneGraph)->Args({20, 60})->Args({20, 1000})->Args({40, 60});

}  // namespace
