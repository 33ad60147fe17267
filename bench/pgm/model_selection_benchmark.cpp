// The cost of choosing a CRF's L2 strengths by inner cross-validation
// (pgm/model_selection.hpp) and of what the pick is scored by: 300 scene
// graphs of 20 nodes, 9 classes, in 15 groups (5 inner folds), the default
// grids (4 + 5 candidates), one unary mode, ICM scoring the accuracy; the
// log-loss adds one loopy-BP marginal solve per held-out graph and
// candidate (the junction tree is too wide for these graphs). Arg: 0
// accuracy, 1 log-loss.
#include <benchmark/benchmark.h>

#include <vector>

#include "crf_bench_data.hpp"
#include "pgm/methods.hpp"
#include "pgm/model_selection.hpp"

namespace {

void BM_SelectionScore(benchmark::State& state) {
  const pgm_bench::SceneShape shape;
  const auto data = pgm_bench::make_scenes(shape, 300, 5);
  const std::vector<pgm::ModelVariant> variants{{"potts", pgm_bench::shape_model(shape)}};
  const auto icm = pgm::make_map_solver(pgm::Method::kIcm);
  pgm::SelectionOptions o;
  o.num_threads = 1;
  const int kind = static_cast<int>(state.range(0));
  if (kind > 0) {
    o.score = pgm::SelectionScore::kLogLoss;
    o.marginal_method = pgm::Method::kLoopyBp;
  }
  pgm::SelectionResult r;
  for (auto _ : state) {
    r = pgm::select_hyperparameters(variants, data, {}, {}, *icm, o);
    benchmark::DoNotOptimize(r.chosen);
  }
  state.counters["candidates"] = static_cast<double>(r.candidates.size());
  state.counters["folds"] = r.folds;
  const pgm::SelectionCandidate* best = r.best();
  state.counters["chosen_l2_edge"] = best != nullptr && best->l2_edge != pgm::kNoEdges ? best->l2_edge : -1.0;
  state.SetLabel(kind == 0 ? "accuracy (icm)" : "log-loss (lbp)");
}

BENCHMARK(BM_SelectionScore)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
