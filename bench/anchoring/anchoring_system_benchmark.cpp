// Per-frame cost of the anchoring pipeline without reading the cloud:
// association (gated similarities + Hungarian on the gated components),
// scene graph, Table 2/3 features, CRF instantiation and MAP inference, for
// N objects in the scene graph. Two layouts: the 1.6 m x 0.9 m table, whose
// density grows with N (its context edges grow as N^2), and a room-sized
// area at the density of 20 objects on the table (13.9 objects per square
// metre), whose edges grow as N. Targets (docs/anchoring/pipeline.md): 20
// objects reacquired under 150 us; 20 -> 40 on the table at most 6x; 400 in
// a room under 2 ms.
#include <cmath>
#include <random>
#include <utility>

#include <benchmark/benchmark.h>

#include "anchoring/anchoring_system.hpp"

namespace {

using namespace anchoring;

AnchoringModel random_model(unsigned seed) {
  const std::vector<std::string> cats{"sugar_pot", "milk_pot", "coffee_jug", "mug",       "dish",
                                      "fork",      "knife",    "spoon",      "table_sign"};
  AnchoringModel m;
  m.categories = cats;
  m.crf = make_crf_model(cats);
  std::mt19937 rng(seed);
  std::normal_distribution<double> w(0.0, 0.5);
  std::vector<double> p(static_cast<std::size_t>(m.crf.num_parameters()));
  for (auto& v : p) v = w(rng);
  m.crf.set_parameters(p);
  // The similarity SVM of the bundled demo model (data/demo/model.json),
  // trained on simulated scenes: "same object" only for a close pair of
  // similar confidences, as a trained model says.
  m.similarity = SimilarityModel(features::SimilarityFeatureSet::kA, 9, {0.4238697492835393, 0.6643447735061425},
                                 {0.30821711996603796, 0.3186913344723385}, {0.9650479923165577, 0.26207321977985665},
                                 1.0610593559688857);
  m.context_range = 0.6;
  return m;
}

// n objects spread over a w x h area (a 1.6 m x 0.9 m table by default) with
// random confidences.
std::vector<Detection> table_objects(int n, unsigned seed, double w = 1.6, double h = 0.9) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0.05, w - 0.05), y(0.05, h - 0.05), c(0.0, 1.0);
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

Frame make_frame(double stamp, std::vector<Detection> dets, double w = 1.6, double h = 0.9) {
  Frame f;
  f.stamp = stamp;
  f.table = features::Table::from_polygon({{0, 0}, {w, 0}, {w, h}, {0, h}}, 0.75);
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

// The room-sized area holding n objects at the density of 20 on the table:
// the table's aspect, scaled by sqrt(n / 20).
std::pair<double, double> room_size(int n) {
  const double scale = std::sqrt(static_cast<double>(n) / 20.0);
  return {1.6 * scale, 0.9 * scale};
}

// One layout and one kind of frame, N = state.range(0): `room` picks the
// area, `reacquired` gives every object a new track id each frame (else all
// are tracked). Counters: nodes, context edges. The complexity N is objects
// plus edges, so the fit tells whether the cost is linear in them.
void frame_benchmark(benchmark::State& state, bool room, bool reacquired) {
  const int n = static_cast<int>(state.range(0));
  const auto [w, h] = room ? room_size(n) : std::pair<double, double>{1.6, 0.9};
  const AnchoringModel model = random_model(1);
  AnchoringSystem sys(model);
  std::vector<Detection> dets = table_objects(n, 2, w, h);
  std::int64_t next_track = 0;
  for (auto& d : dets) d.track_id = next_track++;
  double stamp = 0.0;
  auto step = [&] {
    if (reacquired) {
      for (auto& d : dets) d.track_id = next_track++;
    }
    return sys.process(make_frame(stamp += 0.5, dets, w, h));
  };
  FrameResult r = step();
  const int edges = r.scene_graph_edges;
  for (auto _ : state) {
    r = step();
    benchmark::DoNotOptimize(r.events.data());
  }
  state.counters["nodes"] = r.scene_graph_nodes;
  state.counters["edges"] = edges;
  state.SetComplexityN(room ? n + edges : n);
}

void BM_TableTracked(benchmark::State& state) { frame_benchmark(state, false, false); }
void BM_TableReacquired(benchmark::State& state) { frame_benchmark(state, false, true); }
void BM_RoomTracked(benchmark::State& state) { frame_benchmark(state, true, false); }
void BM_RoomReacquired(benchmark::State& state) { frame_benchmark(state, true, true); }
#define CA_FRAME_SIZES ->Arg(10)->Arg(20)->Arg(40)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_TableTracked) CA_FRAME_SIZES->Complexity();
BENCHMARK(BM_TableReacquired) CA_FRAME_SIZES->Complexity();
BENCHMARK(BM_RoomTracked) CA_FRAME_SIZES->Complexity(benchmark::oN);
BENCHMARK(BM_RoomReacquired) CA_FRAME_SIZES->Complexity(benchmark::oN);
#undef CA_FRAME_SIZES

}  // namespace
