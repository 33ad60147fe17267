#include "anchoring/run_driver.hpp"

#include <algorithm>
#include <optional>
#include <ostream>
#include <variant>

#include "pgm/run_monitor.hpp"

namespace anchoring {

void RunObserver::on_fluent(const FluentLine&, const std::vector<Event>&, const AnchoringSystem&) {}
void RunObserver::on_truth(const TruthLine&, const AnchoringSystem&) {}
void RunObserver::on_frame(std::int64_t, const Frame&, const FrameResult&, const AnchoringSystem&) {}

RunStatistics run_recording(RecordingSource& reader, AnchoringSystem& system, std::span<RunObserver* const> observers,
                            const RunDriverOptions& options) {
  RunStatistics stats;
  const bool clouds = options.load_clouds && system.options().detect_removed && reader.header().camera.has_value();
  while (auto item = reader.next()) {
    if (const auto* fluent = std::get_if<FluentLine>(&*item)) {
      const std::vector<Event> events = system.find(*fluent);
      for (RunObserver* o : observers) o->on_fluent(*fluent, events, system);
      continue;
    }
    if (const auto* truth = std::get_if<TruthLine>(&*item)) {
      for (RunObserver* o : observers) o->on_truth(*truth, system);
      continue;
    }
    const auto& frame = std::get<Frame>(*item);
    std::optional<features::OrganizedCloud> cloud;
    if (clouds && frame.cloud) {
      cloud = reader.load_cloud(frame);
      ++stats.clouds;
    }
    const pgm::Stopwatch watch;
    const FrameResult result = system.process(frame, cloud ? &*cloud : nullptr);
    stats.pipeline_seconds += watch.seconds();
    for (RunObserver* o : observers) o->on_frame(stats.frames, frame, result, system);
    ++stats.frames;
    stats.detections += static_cast<long>(frame.detections.size());
  }
  return stats;
}

EventLogObserver::EventLogObserver(std::ostream& out, std::vector<std::string> categories)
    : out_(out), categories_(std::move(categories)), counts_(kEventKinds.size(), 0) {}

void EventLogObserver::write(const Event& e) {
  ++counts_[static_cast<std::size_t>(e.kind)];
  out_ << to_json(e, categories_).dump() << '\n';
}

void EventLogObserver::on_fluent(const FluentLine&, const std::vector<Event>& events, const AnchoringSystem&) {
  for (const auto& e : events) write(e);
}

void EventLogObserver::on_frame(std::int64_t, const Frame&, const FrameResult& result, const AnchoringSystem&) {
  for (const auto& e : result.events) write(e);
}

long EventLogObserver::count(EventKind kind) const { return counts_[static_cast<std::size_t>(kind)]; }

}  // namespace anchoring
