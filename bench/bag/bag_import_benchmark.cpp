// import_bag on the bag of a simulated 1,000-frame recording (160 x 120
// clouds on every 4th frame, as the simulator's defaults): the target is
// under 10 s per import. The recording and its bag are made once.
//
//   build/bench/bag/bag_import_benchmark
#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

#include "anchoring/bag/bag_export.hpp"
#include "anchoring/bag/bag_import.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/simulator.hpp"

namespace {

struct Fixture {
  std::filesystem::path dir, bag;
  long frames = 0;
  std::uintmax_t bag_bytes = 0;
  Fixture() {
    dir = std::filesystem::temp_directory_path() / ("anchoring_bag_benchmark_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    anchoring::SimulatorOptions o;
    o.scenes = 1;
    o.seed = 3;
    o.min_stops = 5;
    o.max_stops = 5;
    o.dwell_time = 100.0;  // 5 stops of about 200 frames
    anchoring::simulate_dataset(o, dir / "sim");
    const auto recording = dir / "sim" / "scene_01";
    anchoring::RecordingReader reader(recording);
    while (auto item = reader.next()) frames += std::holds_alternative<anchoring::Frame>(*item);
    bag = dir / "scene.bag";
    anchoring::bag::export_bag(recording, bag);
    bag_bytes = std::filesystem::file_size(bag);
  }
  ~Fixture() { std::filesystem::remove_all(dir); }
};

void BM_ImportBag(benchmark::State& state) {
  static Fixture fixture;
  const auto out = fixture.dir / "imported";
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(out);
    state.ResumeTiming();
    const auto s = anchoring::bag::import_bag(fixture.bag, out);
    benchmark::DoNotOptimize(s.frames);
  }
  state.counters["frames"] = static_cast<double>(fixture.frames);
  state.counters["bag_MB"] = static_cast<double>(fixture.bag_bytes) / 1e6;
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(fixture.frames), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ImportBag)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
