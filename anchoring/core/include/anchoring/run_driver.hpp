#pragma once
// The one loop that runs the anchoring system over a recording. `anchoring
// run`, `anchoring train` (training on the scene graphs the pipeline builds)
// and every fold of `anchoring evaluate` go through it; what each does with
// the run is an observer: the event log, the blackboard
// (anchoring/blackboard_observer.hpp), the replay, the scoring, the
// collection of training graphs. The recording comes from a RecordingSource,
// usually a RecordingReader (anchoring/recording_reader.hpp).
//
//   RecordingReader reader(dir);
//   AnchoringSystem system(model, options, reader.header().camera);
//   EventLogObserver log(out, model.categories);
//   RunObserver* observers[] = {&log};
//   const RunStatistics s = run_recording(reader, system, observers);

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "anchoring/anchoring_system.hpp"
#include "anchoring/recording.hpp"
#include "anchoring/recording_source.hpp"

namespace anchoring {

/// Sees every step of a run. Each call comes after the system has handled
/// the item, so `system.world()` is the state after it.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  /// A fluent line (Find); `events` is what it produced (maybe nothing).
  virtual void on_fluent(const FluentLine& fluent, const std::vector<Event>& events, const AnchoringSystem& system);
  /// A ground-truth line (evaluation only; the system never sees it).
  virtual void on_truth(const TruthLine& truth, const AnchoringSystem& system);
  /// A frame and what the pipeline did with it; `frame_index` is its 0-based
  /// count in the recording.
  virtual void on_frame(std::int64_t frame_index, const Frame& frame, const FrameResult& result,
                        const AnchoringSystem& system);
};

struct RunStatistics {
  long frames = 0;
  long detections = 0;
  long clouds = 0;                // clouds loaded for removed-object detection
  double pipeline_seconds = 0.0;  // wall time inside AnchoringSystem::process
};

struct RunDriverOptions {
  /// Load the clouds of the frames that have one (removed-object detection
  /// needs them; a run with detection off never loads them).
  bool load_clouds = true;
};

/// Reads the recording (a RecordingReader or any other source) to its end, feeds every fluent and frame to `system`
/// and tells every observer, in order. Throws RecordingError on a malformed
/// line (after the observers saw everything before it).
RunStatistics run_recording(RecordingSource& reader, AnchoringSystem& system, std::span<RunObserver* const> observers,
                            const RunDriverOptions& options = {});

/// An observer made from functions (progress lines, a replay recorder,
/// scoring); an empty function is not called.
class CallbackObserver : public RunObserver {
 public:
  using FrameCallback = std::function<void(std::int64_t frame_index, const Frame& frame, const FrameResult& result,
                                           const AnchoringSystem& system)>;
  using FluentCallback =
      std::function<void(const FluentLine& fluent, const std::vector<Event>& events, const AnchoringSystem& system)>;
  using TruthCallback = std::function<void(const TruthLine& truth, const AnchoringSystem& system)>;

  explicit CallbackObserver(FrameCallback frame, FluentCallback fluent = {}, TruthCallback truth = {})
      : frame_(std::move(frame)), fluent_(std::move(fluent)), truth_(std::move(truth)) {}
  void on_frame(std::int64_t frame_index, const Frame& frame, const FrameResult& result,
                const AnchoringSystem& system) override {
    if (frame_) frame_(frame_index, frame, result, system);
  }
  void on_fluent(const FluentLine& fluent, const std::vector<Event>& events, const AnchoringSystem& system) override {
    if (fluent_) fluent_(fluent, events, system);
  }
  void on_truth(const TruthLine& truth, const AnchoringSystem& system) override {
    if (truth_) truth_(truth, system);
  }

 private:
  FrameCallback frame_;
  FluentCallback fluent_;
  TruthCallback truth_;
};

/// Writes every event as one JSON line (the `anchoring run` format,
/// docs/anchoring/pipeline.md) and counts them by kind.
class EventLogObserver : public RunObserver {
 public:
  EventLogObserver(std::ostream& out, std::vector<std::string> categories);
  void on_fluent(const FluentLine& fluent, const std::vector<Event>& events, const AnchoringSystem& system) override;
  void on_frame(std::int64_t frame_index, const Frame& frame, const FrameResult& result,
                const AnchoringSystem& system) override;
  /// Events of `kind` so far.
  long count(EventKind kind) const;

 private:
  void write(const Event& e);

  std::ostream& out_;
  std::vector<std::string> categories_;
  std::vector<long> counts_;
};

}  // namespace anchoring
