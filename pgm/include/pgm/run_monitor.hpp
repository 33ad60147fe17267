#pragma once
// How every solver times, reports and stops its run. A solver makes one
// RunMonitor at the start of solve() from its options (the iteration callback
// and the wall-time limit max_seconds), hands it each iteration, stops when
// it says so, and lets it fill the RunStats of the result:
//
//   RunMonitor monitor(options.callback, options.max_seconds);
//   bool converged = false;
//   for (int it = 1; it <= options.max_iterations; ++it) {
//     const double change = sweep();
//     converged = change < options.tolerance;
//     if (!monitor.iteration({it, change, energy}, converged)) break;
//   }
//   monitor.finish(result, converged ? StopReason::kConverged : StopReason::kIterationLimit);
//
// The callback sees every iteration, 1, 2, ..., in order, the last one
// included. A run ends early when the callback returns false
// (StopReason::kCallback) or when max_seconds have passed after an iteration
// that did not end the run anyway (kTimeLimit); either way it is not
// converged. Otherwise the solver's own reason stands (converged, iteration
// limit, ...). Non-iterative methods use a Stopwatch, or a RunMonitor with no
// callback and no limit, for seconds and their reason (kExact, kSinglePass).

#include <cmath>

#include "pgm/inference.hpp"

namespace pgm {

/// A clock: seconds since some fixed point, never decreasing. Injectable so
/// that tests can run a monitor on a fake clock.
using Clock = double (*)();

/// std::chrono::steady_clock in seconds: the clock of every solver.
double steady_clock_seconds();

/// Wall time since construction (or the last restart).
class Stopwatch {
 public:
  explicit Stopwatch(Clock clock = &steady_clock_seconds) : clock_(clock), start_(clock()) {}
  /// Seconds since the start.
  double seconds() const { return clock_() - start_; }
  void restart() { start_ = clock_(); }

 private:
  Clock clock_;
  double start_;
};

/// Fills `stats` for a run of a method that does not iterate: `iterations`
/// passes, last_change 0, stop_reason = `reason`, converged =
/// is_converged(reason), seconds of `watch`.
inline void finish_single_pass(RunStats& stats, const Stopwatch& watch, StopReason reason, int iterations = 1) {
  stats.iterations = iterations;
  stats.last_change = 0.0;
  stats.stop_reason = reason;
  stats.converged = is_converged(reason);
  stats.seconds = watch.seconds();
}

/// Throws OptionsError "<prefix>max_seconds must be >= 0 (0 or inf: no
/// limit), got X" for a negative or NaN limit: the check of every iterative
/// method's Options::validate().
void validate_max_seconds(double max_seconds, const char* prefix = "");

/// One run of a solver: its stopwatch, its callback and its time limit (see
/// the header comment). Not copyable; one per solve.
class RunMonitor {
 public:
  /// `callback` may be empty and must outlive the monitor; `max_seconds` 0
  /// or infinite means no time limit (validate_max_seconds rejects the rest).
  explicit RunMonitor(const IterationCallback& callback, double max_seconds = 0.0, Clock clock = &steady_clock_seconds)
      : callback_(callback),
        limited_(max_seconds > 0.0 && std::isfinite(max_seconds)),
        max_seconds_(max_seconds),
        watch_(clock) {}
  RunMonitor(const RunMonitor&) = delete;
  RunMonitor& operator=(const RunMonitor&) = delete;

  /// After iteration `info.iteration`: records it (iterations, last_change),
  /// calls the callback, and, unless `last` (the solver ends the run after
  /// this iteration anyway: converged, or at its limit), checks the time
  /// limit. Returns whether the run goes on: false when `last`, when the
  /// callback returned false, or when the time is up.
  bool iteration(const IterationInfo& info, bool last = false) {
    iterations_ = info.iteration;
    last_change_ = info.change;
    if (callback_ && !callback_(info)) {
      stop_ = StopReason::kCallback;
      return false;
    }
    if (last) return false;
    if (limited_ && watch_.seconds() >= max_seconds_) {
      stop_ = StopReason::kTimeLimit;
      return false;
    }
    return true;
  }

  /// Whether the callback or the time limit ended the run.
  bool interrupted() const { return stop_ != StopReason::kNone; }
  /// kCallback or kTimeLimit when interrupted, else `natural` (the solver's
  /// own reason).
  StopReason reason(StopReason natural) const { return interrupted() ? stop_ : natural; }
  /// The number of the last iteration reported (0: none).
  int iterations() const { return iterations_; }
  /// The change of the last iteration reported (0 before the first).
  double last_change() const { return last_change_; }
  double seconds() const { return watch_.seconds(); }

  /// Fills `stats`: iterations and last_change of the last iteration
  /// reported, stop_reason = reason(natural), converged =
  /// is_converged(stop_reason), seconds since the monitor was made.
  void finish(RunStats& stats, StopReason natural) const {
    stats.iterations = iterations_;
    stats.last_change = last_change_;
    stats.stop_reason = reason(natural);
    stats.converged = is_converged(stats.stop_reason);
    stats.seconds = watch_.seconds();
  }

 private:
  const IterationCallback& callback_;
  bool limited_;
  double max_seconds_;
  Stopwatch watch_;
  int iterations_ = 0;
  double last_change_ = 0.0;
  StopReason stop_ = StopReason::kNone;
};

}  // namespace pgm
