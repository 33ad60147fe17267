#pragma once
// Greedy ICM: at every step apply the single-variable label change with the
// largest energy decrease (ties: lowest variable, then lowest label), until no
// change decreases the energy. Ends in a local optimum with respect to single
// flips (when not cut short by max_steps or the callback) and never worse than
// its start.

#include <cstdint>
#include <string>

#include "pgm/icm.hpp"
#include "pgm/inference.hpp"
#include "pgm/pairwise_model.hpp"

namespace pgm {

struct GreedyIcmOptions {
  IcmStart start = IcmStart::kUnaryMaximum;
  /// The start when start == kGiven: one label per variable.
  Assignment initial;
  /// Upper limit on flips (>= 1).
  int max_steps = 1000000;
  /// Seeds the random start.
  std::uint64_t seed = 1;
  /// Called after every flip with the step number, the energy decrease of the
  /// flip and the energy after it; false stops (converged = false).
  IterationCallback callback;

  /// Throws OptionsError naming the bad field.
  void validate() const;
};

class GreedyIcm : public MapSolver {
 public:
  using Options = GreedyIcmOptions;

  explicit GreedyIcm(Options options = {});

  std::string name() const override { return "greedy-icm"; }
  MapResult solve(const FactorGraph& graph) const override;
  /// The pairwise path without conversion.
  MapResult solve(const PairwiseModel& model) const override;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace pgm
