// Cost of one blackboard synchronisation (one store transaction) per frame.
//
//   build/bench/anchoring/anchoring_blackboard_benchmark
//
// Arguments: number of anchors on the blackboard, and how many of them move
// past the pose threshold each frame (the rest are sent as updates below the
// threshold, as Track does for still objects).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "anchoring/blackboard.hpp"

namespace {

namespace fs = std::filesystem;

anchoring::ObjectState anchor_state(int i, double x) {
  anchoring::ObjectState s;
  s.category = "Mug";
  s.pose.position = {x, 0.2 * i, 0.75};
  s.pose.yaw = 0.1 * i;
  s.box_pose = s.pose;
  s.box_size = {0.08, 0.09, 0.10};
  return s;
}

void run_sync(benchmark::State& state, bool full_sync) {
  const int anchors = static_cast<int>(state.range(0));
  const int moving = static_cast<int>(state.range(1));
  const fs::path dir = fs::temp_directory_path() / ("bb_bench_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    anchoring::Blackboard::Options o;
    o.store.full_sync = full_sync;
    anchoring::Blackboard bb((dir / "bb.db").string(), o);
    anchoring::FrameChanges first;
    first.stamp = 1.0;
    for (int i = 0; i < anchors; ++i) first.discovered.push_back(anchor_state(i, 0.0));
    const auto symbols = bb.synchronize(first).discovered;

    long frame = 1;
    for (auto _ : state) {
      ++frame;
      anchoring::FrameChanges c;
      c.stamp = 1.0 + 0.1 * static_cast<double>(frame);  // 10 Hz, timeout never reached for movers
      for (int i = 0; i < anchors; ++i) {
        // Movers jump 5 cm per frame (past the 2 cm threshold); the others jitter by 1 mm.
        const double x = i < moving ? 0.05 * static_cast<double>(frame) : 0.001 * (frame % 2);
        auto s = anchor_state(i, x);
        s.symbol = symbols[static_cast<std::size_t>(i)];
        c.updated.push_back(std::move(s));
      }
      benchmark::DoNotOptimize(bb.synchronize(c));
    }
    state.SetItemsProcessed(state.iterations() * anchors);
    state.counters["frames/s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  }
  fs::remove_all(dir);
}

void BM_BlackboardSync(benchmark::State& state) { run_sync(state, false); }
void BM_BlackboardSyncFullFsync(benchmark::State& state) { run_sync(state, true); }

// {anchors, moving}: 20 anchors all / few / none moving, then scaling with all moving.
BENCHMARK(BM_BlackboardSync)
    ->Args({20, 20})
    ->Args({20, 2})
    ->Args({20, 0})
    ->Args({5, 5})
    ->Args({10, 10})
    ->Args({40, 40})
    ->Args({80, 80})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BlackboardSyncFullFsync)->Args({20, 20})->Args({20, 2})->Unit(benchmark::kMicrosecond);

}  // namespace
