// Training one leave-one-scene-out fold of the default simulated dataset
// (`anchoring simulate`, seed 1, without clouds, which training does not
// read): the CRF with its L2 strengths selected by inner cross-validation,
// as `anchoring train --l2-node auto --l2-edge auto` does, and the
// similarity SVM. The recordings are simulated once into a temporary
// directory and read once; the benchmark times train_anchoring_model.
// (The selection is `--l2-node auto --l2-edge auto`; the system's default is
// fixed strengths.)
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <unistd.h>

#include "anchoring/recording_reader.hpp"
#include "anchoring/simulator.hpp"
#include "anchoring/training.hpp"

namespace {

struct FoldData {
  anchoring::TrainingData data;
  int scenes = 0;
};

const FoldData& fold_data() {
  static const FoldData d = [] {
    FoldData out;
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("crf_training_fold_bench_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    anchoring::SimulatorOptions so;
    so.seed = 1;
    so.cloud_every = 0;
    anchoring::simulate_dataset(so, dir);
    out.scenes = so.scenes;
    // Scene 1 is the held-out scene of this fold.
    for (int s = 2; s <= so.scenes; ++s) {
      anchoring::RecordingReader reader(dir / ((s < 10 ? "scene_0" : "scene_") + std::to_string(s)),
                                        {.check_clouds = false});
      anchoring::collect_training_data(reader, {}, out.data);
    }
    std::filesystem::remove_all(dir);
    return out;
  }();
  return d;
}

// Arg: 1 = selection by inner cross-validation (default_crf_selection(), the
// default), 0 = the fixed strengths of default_crf_objective().
void BM_AnchoringTrainingFold(benchmark::State& state) {
  const FoldData& d = fold_data();
  anchoring::AnchoringTrainingOptions options;
  if (state.range(0) == 0) options.selection.reset();
  anchoring::AnchoringModel model;
  for (auto _ : state) {
    model = anchoring::train_anchoring_model(d.data, options);
    benchmark::DoNotOptimize(model.crf.parameters().data());
  }
  state.counters["train_scenes"] = d.scenes - 1;
  state.counters["crf_graphs"] = static_cast<double>(d.data.graphs.size());
  state.counters["similarity_pairs"] = static_cast<double>(d.data.similarity.size());
  if (model.crf_training) {
    state.counters["l2_edge"] = model.crf_training->l2_edge;
    if (model.crf_training->selection) state.counters["selection_s"] = model.crf_training->selection->seconds;
  }
}

BENCHMARK(BM_AnchoringTrainingFold)->Arg(1)->Arg(0)->Unit(benchmark::kSecond)->Iterations(3);

}  // namespace
