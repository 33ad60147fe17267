// Cost of the blackboard's whole-store check and of its queries as the store
// grows with the frames a run has written (docs/anchoring/blackboard.md).
//
//   build/bench/anchoring/anchoring_blackboard_query_benchmark
//
// Argument: frames on the store. Each store is written once through
// Blackboard::synchronize at 10 Hz: 15 objects on the table, 3 of them moving
// past the pose threshold in every frame (in turn, so each object gets a new
// revision every 5th frame), and every 100th frame one object taken away and
// a new one discovered. A 10,000-frame store holds about 90,000 fluents and
// 500,000 properties. The stores live in a temporary directory for the whole
// run and are removed at its end.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "anchoring/blackboard.hpp"

namespace {

namespace fs = std::filesystem;

constexpr int kObjects = 15;
constexpr int kMovingPerFrame = 3;
constexpr int kReplaceEvery = 100;
constexpr double kPeriod = 0.1;  // s

fs::path store_directory() { return fs::temp_directory_path() / ("bb_query_bench_" + std::to_string(::getpid())); }

double stamp_of(long frame) { return 1.0 + kPeriod * static_cast<double>(frame); }

anchoring::ObjectState object_state(int slot, double x) {
  anchoring::ObjectState s;
  s.category = "Mug";
  s.pose.position = {x, 0.2 * slot, 0.75};
  s.pose.yaw = 0.1 * slot;
  s.box_pose = s.pose;
  s.box_size = {0.08, 0.09, 0.10};
  return s;
}

// The store of `frames` frames, written on first use.
std::string store_of(long frames) {
  const fs::path path = store_directory() / ("frames_" + std::to_string(frames) + ".db");
  if (fs::exists(path)) return path.string();
  fs::create_directories(path.parent_path());
  anchoring::Blackboard bb(path.string());
  std::vector<std::string> symbols(kObjects);
  std::vector<double> x(kObjects, 0.0);
  anchoring::FrameChanges first;
  first.stamp = stamp_of(0);
  for (int i = 0; i < kObjects; ++i) first.discovered.push_back(object_state(i, 0.0));
  symbols = bb.synchronize(first).discovered;
  for (long f = 1; f < frames; ++f) {
    anchoring::FrameChanges c;
    c.stamp = stamp_of(f);
    const int replaced = f % kReplaceEvery == 0 ? static_cast<int>((f / kReplaceEvery) % kObjects) : -1;
    for (int i = 0; i < kObjects; ++i) {
      if (i == replaced) continue;
      // 3 objects move 5 cm (past the 2 cm threshold), the others stand still.
      if ((i + f) % (kObjects / kMovingPerFrame) == 0) x[static_cast<std::size_t>(i)] += 0.05;
      auto s = object_state(i, x[static_cast<std::size_t>(i)]);
      s.symbol = symbols[static_cast<std::size_t>(i)];
      c.updated.push_back(std::move(s));
    }
    if (replaced >= 0) {
      c.destroyed.push_back(symbols[static_cast<std::size_t>(replaced)]);
      x[static_cast<std::size_t>(replaced)] = 0.0;
      c.discovered.push_back(object_state(replaced, 0.0));
    }
    const auto r = bb.synchronize(c);
    if (replaced >= 0) symbols[static_cast<std::size_t>(replaced)] = r.discovered.at(0);
  }
  return path.string();
}

anchoring::Blackboard open_read_only(const std::string& path) {
  anchoring::Blackboard::Options o;
  o.store.mode = anchoring::BlackboardStore::Mode::kReadOnly;
  return anchoring::Blackboard(path, o);
}

void set_counters(benchmark::State& state, long frames) {
  state.SetComplexityN(frames);
  state.counters["frames"] = static_cast<double>(frames);
}

// `anchoring blackboard FILE check`: BlackboardStore::check on the whole store.
void BM_BlackboardCheck(benchmark::State& state) {
  const long frames = state.range(0);
  const auto board = open_read_only(store_of(frames));
  std::size_t problems = 0;
  for (auto _ : state) problems += board.store().check().size();
  if (problems != 0) state.SkipWithError("check found problems on a sound store");
  set_counters(state, frames);
}

// `objects --at T`, T in the middle of the run.
void BM_BlackboardObjectsAt(benchmark::State& state) {
  const long frames = state.range(0);
  const auto board = open_read_only(store_of(frames));
  const double t = stamp_of(frames / 2) + 0.5 * kPeriod;
  for (auto _ : state) benchmark::DoNotOptimize(board.objects_at(t));
  set_counters(state, frames);
}

// `changes --from T1 --to T2` over one second in the middle of the run.
void BM_BlackboardChanges(benchmark::State& state) {
  const long frames = state.range(0);
  const auto board = open_read_only(store_of(frames));
  const double t = stamp_of(frames / 2);
  for (auto _ : state) benchmark::DoNotOptimize(board.changes(t, t + 1.0));
  set_counters(state, frames);
}

// `history SYMBOL` of an object on the table for the first 100 frames.
void BM_BlackboardHistory(benchmark::State& state) {
  const long frames = state.range(0);
  const auto board = open_read_only(store_of(frames));
  for (auto _ : state) benchmark::DoNotOptimize(board.history("mug1"));
  set_counters(state, frames);
}

// `objects` (now) and opening the store, which every command does.
void BM_BlackboardOpenAndCurrentObjects(benchmark::State& state) {
  const long frames = state.range(0);
  const std::string path = store_of(frames);
  for (auto _ : state) benchmark::DoNotOptimize(open_read_only(path).current_objects());
  set_counters(state, frames);
}

#define FRAME_COUNTS ->Arg(1000)->Arg(2000)->Arg(5000)->Arg(10000)->Unit(benchmark::kMillisecond)
BENCHMARK(BM_BlackboardCheck) FRAME_COUNTS->Complexity(benchmark::oN);
BENCHMARK(BM_BlackboardObjectsAt) FRAME_COUNTS->Complexity();
BENCHMARK(BM_BlackboardChanges) FRAME_COUNTS->Complexity();
BENCHMARK(BM_BlackboardHistory) FRAME_COUNTS->Complexity();
BENCHMARK(BM_BlackboardOpenAndCurrentObjects) FRAME_COUNTS->Complexity();
#undef FRAME_COUNTS

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(store_directory(), ec);
  return 0;
}
