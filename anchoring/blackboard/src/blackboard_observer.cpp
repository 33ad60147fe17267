#include "anchoring/blackboard_observer.hpp"

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "anchoring/blackboard.hpp"

namespace anchoring {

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
