// One cross-validation fold of the paper's size (Section 5.2): 9 classes,
// 7 node features, 6 edge features (5 columns + the bias, as in Table 3),
// 15 scenes of 200 scene graphs of 20 nodes; train on 14 scenes (2800
// graphs) with L-BFGS until ftol_rel = 1e-7. The paper reports 1421.5 s per fold.
#include <benchmark/benchmark.h>

#include <vector>

#include "crf_bench_data.hpp"
#include "pgm/crf_trainer.hpp"
#include "pgm/evaluation.hpp"

namespace {

void BM_CrfTrainingFold(benchmark::State& state) {
  pgm_bench::SceneShape shape;
  shape.node_features = 7;
  shape.edge_features = 5;
  shape.edge_bias = true;
  const auto data = pgm_bench::make_scenes(shape, 3000, 11);
  const auto folds = pgm::leave_one_group_out(data);
  std::vector<pgm::LabelledCrfGraph> train;
  for (int g : folds[0].train) train.push_back(data[static_cast<std::size_t>(g)]);
  pgm::PseudoLikelihoodOptions po;
  po.num_threads = static_cast<int>(state.range(0));
  pgm::TrainerOptions to;
  pgm::TrainingSummary s;
  int weights = 0;
  for (auto _ : state) {
    pgm::CrfModel model = pgm_bench::shape_model(shape);
    weights = model.num_parameters();
    s = pgm::train(model, train, po, to);
    benchmark::DoNotOptimize(model.parameters().data());
  }
  state.counters["train_graphs"] = static_cast<double>(train.size());
  state.counters["weights"] = weights;
  state.counters["evaluations"] = s.evaluations;
  state.counters["iterations"] = s.iterations;
  state.counters["final_objective"] = s.final_objective;
  state.SetLabel(s.termination);
}

BENCHMARK(BM_CrfTrainingFold)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
