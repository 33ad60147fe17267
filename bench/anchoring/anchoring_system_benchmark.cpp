// Per-frame cost of the anchoring pipeline without reading the cloud:
// association (similarity matrix + Hungarian), scene graph, Table 2/3
// features, CRF instantiation and MAP inference, for N objects in the scene
// graph. Target (issue): under 1 ms per frame with 20 objects.
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "anchoring/anchoring_system.hpp"

namespace {

using namespace anchoring;

AnchoringModel random_model(unsigned seed) {
  const std::vector<std::string> cats{"sugar_pot", "milk_pot", "coffee_jug", "mug", "dish",
                                      "fork", "knife", "spoon", "table_sign"};
  AnchoringModel m;
  m.categories = cats;
  m.crf = make_crf_model(cats);
  std::mt19937 rng(seed);
  std::normal_distribution<double> w(0.0, 0.5);
  std::vector<double> p(static_cast<std::size_t>(m.crf.num_parameters()));
  for (auto& v : p) v = w(rng);
  m.crf.set_parameters(p);
  const double r = 1.0 / std::sqrt(2.0);
  m.similarity = SimilarityModel(features::SimilarityFeatureSet::kA, 9, {0.0, 0.0}, {1.0, 1.0}, {r, r}, -0.3 * r);
  m.context_range = 0.6;
  return m;
}

// n objects spread over a 1.6 m x 0.9 m table with random confidences.
std::vector<Detection> table_objects(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0.05, 1.55), y(0.05, 0.85), c(0.0, 1.0);
  std::vector<Detection> out;
  for (int i = 0; i < n; ++i) {
    Detection d;
    d.box.center = {x(rng), y(rng), 0.8};
    d.box.size = {0.08, 0.1, 0.1};
    d.confidences.resize(9);
    double sum = 0.0;
    for (auto& v : d.confidences) sum += (v = c(rng));
    for (auto& v : d.confidences) v /= sum;
    out.push_back(d);
  }
  return out;
}

Frame make_frame(double stamp, std::vector<Detection> dets) {
  Frame f;
  f.stamp = stamp;
  f.table = features::Table::from_polygon({{0, 0}, {1.6, 0}, {1.6, 0.9}, {0, 0.9}}, 0.75);
  f.detections = std::move(dets);
  return f;
}

// Every frame all N objects come back under new track ids: N Lose, an N x N
// similarity matrix and Hungarian assignment, N Reacquire, the scene graph
// of N nodes and joint recognition. The heaviest frame the pipeline sees.
void BM_FrameAllReacquired(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const AnchoringModel model = random_model(1);
  AnchoringSystem sys(model);
  std::vector<Detection> dets = table_objects(n, 2);
  std::int64_t next_track = 0;
  double stamp = 0.0;
  auto step = [&] {
    for (auto& d : dets) d.track_id = next_track++;
    return sys.process(make_frame(stamp += 0.5, dets));
  };
  step();
  int nodes = 0;
  for (auto _ : state) {
    const FrameResult r = step();
    nodes = r.scene_graph_nodes;
    benchmark::DoNotOptimize(r.events.data());
  }
  state.counters["nodes"] = nodes;
  state.counters["anchors"] = sys.world().size();
  state.SetComplexityN(n);
}
BENCHMARK(BM_FrameAllReacquired)->DenseRange(5, 40, 5)->Unit(benchmark::kMicrosecond)->Complexity();

// Steady state: N objects tracked under their track ids (Track only), the
// scene graph and joint recognition.
void BM_FrameAllTracked(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const AnchoringModel model = random_model(1);
  AnchoringSystem sys(model);
  std::vector<Detection> dets = table_objects(n, 2);
  for (int i = 0; i < n; ++i) dets[static_cast<std::size_t>(i)].track_id = i;
  double stamp = 0.0;
  sys.process(make_frame(stamp, dets));
  for (auto _ : state) {
    const FrameResult r = sys.process(make_frame(stamp += 0.5, dets));
    benchmark::DoNotOptimize(r.events.data());
  }
  state.SetComplexityN(n);
}
BENCHMARK(BM_FrameAllTracked)->DenseRange(5, 40, 5)->Unit(benchmark::kMicrosecond)->Complexity();

// Half of the N objects are tracked, the other half are untracked anchors
// out of view that join the scene graph through the context range.
void BM_FrameHalfOutOfView(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const AnchoringModel model = random_model(1);
  AnchoringSystem sys(model);
  std::vector<Detection> dets = table_objects(n, 2);
  for (int i = 0; i < n; ++i) dets[static_cast<std::size_t>(i)].track_id = i;
  sys.process(make_frame(0.0, dets));
  std::vector<Detection> half(dets.begin(), dets.begin() + n / 2);
  double stamp = 0.5;
  sys.process(make_frame(stamp, half));
  int nodes = 0;
  for (auto _ : state) {
    const FrameResult r = sys.process(make_frame(stamp += 0.5, half));
    nodes = r.scene_graph_nodes;
    benchmark::DoNotOptimize(r.events.data());
  }
  state.counters["nodes"] = nodes;
}
BENCHMARK(BM_FrameHalfOutOfView)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

}  // namespace
