#pragma once
// Random numbers for the simulator, implemented from std::mt19937_64's raw
// output so results do not depend on the standard library's distributions.

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace anchoring::detail {

/// SplitMix64 step: mixes seeds of independent streams.
inline std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class Random {
 public:
  /// The stream for (seed, scene, purpose).
  Random(std::uint64_t seed, std::uint64_t scene, std::uint64_t purpose)
      : engine_(mix_seed(mix_seed(mix_seed(seed) ^ scene) ^ purpose)) {}

  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform integer in [a, b].
  int integer(int a, int b) {
    const auto span = static_cast<std::uint64_t>(b - a + 1);
    return a + static_cast<int>(static_cast<std::uint64_t>(uniform() * static_cast<double>(span)) % span);
  }
  bool bernoulli(double p) { return uniform() < p; }
  /// Standard normal by Box-Muller (one value per call, no cached state).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double normal(double mean, double sd) { return mean + sd * normal(); }
  /// Index drawn with probability proportional to `weights`.
  int choose(const std::vector<double>& weights) {
    double total = 0.0;
    for (double w : weights) total += w;
    double r = uniform() * total;
    for (std::size_t i = 0; i < weights.size(); ++i) {
      if (r < weights[i]) return static_cast<int>(i);
      r -= weights[i];
    }
    return static_cast<int>(weights.size()) - 1;
  }

 private:
  std::mt19937_64 engine_;
};

/// Standard stream purposes.
enum StreamPurpose : std::uint64_t {
  kStreamScene = 1,
  kStreamPath = 2,
  kStreamRecogniser = 3,
  kStreamCloud = 4,
  kStreamEvents = 5,
  kStreamCategories = 6,    // with scene 0: the dataset's category order
  kStreamTruthRank = 7,     // the true category's rank among the wrong ones, per track
  kStreamExtraObjects = 8,  // objects_per_table: the objects scattered beyond the table setting
};

}  // namespace anchoring::detail
