// Feature extraction for a scene graph: the Table 2 features of every object
// and the Table 3 features of every pair of objects (a complete graph, the
// worst case of a context range larger than the table), on a concave table.
// The paper reports 0.064 s of feature extraction per scene graph (Section 5.4).
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "features/pairwise_features.hpp"
#include "features/similarity_features.hpp"
#include "features/unary_features.hpp"

namespace {

struct Scene {
  features::Table table;
  std::vector<features::OrientedBox> boxes;
};

Scene make_scene(int n, unsigned seed) {
  Scene s;
  // An L-shaped desk, 2 m x 1.6 m.
  s.table = features::Table::from_polygon({{0, 0}, {2.0, 0}, {2.0, 0.8}, {0.8, 0.8}, {0.8, 1.6}, {0, 1.6}}, 0.72);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0.05, 1.95);
  std::uniform_real_distribution<double> y(0.05, 0.75);
  std::uniform_real_distribution<double> side(0.02, 0.5);
  std::uniform_real_distribution<double> yaw(0.0, 6.283);
  for (int i = 0; i < n; ++i) {
    features::OrientedBox b;
    b.size = {side(rng), side(rng), side(rng)};
    b.center = {x(rng), y(rng), 0.72 + b.size.z() / 2};
    b.yaw = yaw(rng);
    s.boxes.push_back(b);
  }
  return s;
}

void BM_SceneGraphFeatures(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene s = make_scene(n, 1);
  std::vector<features::UnaryFeatureVector> unary(static_cast<std::size_t>(n));
  std::vector<features::PairwiseFeatureVector> pairwise(static_cast<std::size_t>(n * (n - 1) / 2));
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      unary[static_cast<std::size_t>(i)] = features::unary_features(s.boxes[static_cast<std::size_t>(i)], s.table);
    }
    std::size_t e = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const auto a = static_cast<std::size_t>(i);
        const auto b = static_cast<std::size_t>(j);
        pairwise[e++] = features::pairwise_features(s.boxes[a], unary[a], s.boxes[b], unary[b], s.table);
      }
    }
    benchmark::DoNotOptimize(unary.data());
    benchmark::DoNotOptimize(pairwise.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());  // scene graphs
  state.SetComplexityN(n);
}
BENCHMARK(BM_SceneGraphFeatures)->RangeMultiplier(2)->Range(5, 80)->Arg(20)->Complexity();

void BM_UnaryFeatures(benchmark::State& state) {
  const Scene s = make_scene(64, 2);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(features::unary_features(s.boxes[i++ & 63], s.table));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_UnaryFeatures);

void BM_SimilarityFeaturesSetD(benchmark::State& state) {
  const Scene s = make_scene(2, 3);
  const Eigen::VectorXd c1 = Eigen::VectorXd::Constant(9, 1.0 / 9.0);
  const Eigen::VectorXd c2 = Eigen::VectorXd::LinSpaced(9, 0.0, 0.2);
  std::vector<double> out(
      static_cast<std::size_t>(features::similarity_feature_count(features::SimilarityFeatureSet::kD, 9)));
  for (auto _ : state) {
    features::similarity_features(features::SimilarityFeatureSet::kD, {s.boxes[0], c1}, {s.boxes[1], c2}, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimilarityFeaturesSetD);

}  // namespace
