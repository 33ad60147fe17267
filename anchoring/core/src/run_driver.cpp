#include "anchoring/run_driver.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <ostream>
#include <variant>

#include "anchoring/blackboard.hpp"

namespace anchoring {

void RunObserver::on_fluent(const FluentLine&, const std::vector<Event>&, const AnchoringSystem&) {}
void RunObserver::on_truth(const TruthLine&, const AnchoringSystem&) {}
void RunObserver::on_frame(std::int64_t, const Frame&, const FrameResult&, const AnchoringSystem&) {}

RunStatistics run_recording(RecordingReader& reader, AnchoringSystem& system, std::span<RunObserver* const> observers,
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
    const auto t0 = std::chrono::steady_clock::now();
    const FrameResult result = system.process(frame, cloud ? &*cloud : nullptr);
    stats.pipeline_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

BlackboardObserver::BlackboardObserver(Blackboard& blackboard) : blackboard_(blackboard) {}

void BlackboardObserver::on_frame(std::int64_t, const Frame& frame, const FrameResult& result,
                                  const AnchoringSystem& system) {
  const WorldModel& world = system.world();
  FrameChanges changes;
  changes.stamp = std::max(frame.stamp, 1e-6);  // the blackboard needs stamps > 0
  auto state_of = [&](AnchorId id) -> std::optional<ObjectState> {
    const int i = world.find_id(id);
    if (i < 0) return std::nullopt;
    const Anchor& a = world[i];
    const std::string category =
        a.category >= 0 ? world.categories()[static_cast<std::size_t>(a.category)] : std::string("object");
    return ObjectState::from_box(a.symbol, category, a.box);
  };
  std::vector<AnchorId> discovered, updated;  // each anchor once per frame
  std::vector<std::string> destroyed;
  for (const auto& e : result.events) {
    if (e.kind == EventKind::kDiscover) discovered.push_back(e.anchor);
  }
  for (const auto& e : result.events) {
    if (e.kind == EventKind::kDestroy || e.kind == EventKind::kMerge) {
      // A merge ends the fluents of the anchor merged away and updates the
      // one it was merged into; an anchor discovered and merged away in the
      // same frame never reaches the blackboard.
      const auto d = std::find(discovered.begin(), discovered.end(), e.anchor);
      if (d != discovered.end()) {
        discovered.erase(d);
      } else {
        destroyed.push_back(e.symbol);
      }
      if (e.kind == EventKind::kMerge && std::find(updated.begin(), updated.end(), e.merged_into) == updated.end()) {
        updated.push_back(e.merged_into);
      }
    } else if (e.kind != EventKind::kDiscover && std::find(updated.begin(), updated.end(), e.anchor) == updated.end()) {
      updated.push_back(e.anchor);
    }
  }
  changes.destroyed = std::move(destroyed);
  for (AnchorId id : discovered) {
    if (auto s = state_of(id)) changes.discovered.push_back(*s);
  }
  for (AnchorId id : updated) {
    if (std::find(discovered.begin(), discovered.end(), id) != discovered.end()) continue;
    if (auto s = state_of(id)) changes.updated.push_back(*s);
  }
  blackboard_.synchronize(changes);
}

}  // namespace anchoring
