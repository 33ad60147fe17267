// Test helper: writes frames to a blackboard store in a loop, as the anchoring
// pipeline would, and reports each committed frame index on stdout.
//
//   anchoring_blackboard_writer STORE LAST_FRAME OBJECTS
//
// Frame k (stamp k + 1 s) holds OBJECTS objects; object in slot i has pose
// (0.1 k, i, 0.7). Every frame moves all objects (new fluents); every fifth
// frame destroys the object of slot (k / 5) mod OBJECTS and discovers a new
// one (a new symbol) in that slot. A restarted writer continues after the
// last committed frame with the objects found on the store, so the content
// of the store after frame K is a function of K alone; the kill test of
// blackboard_test.cpp checks exactly that.

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "anchoring/blackboard.hpp"

namespace {

anchoring::ObjectState slot_state(int slot, long frame) {
  anchoring::ObjectState s;
  s.category = "Mug";
  s.pose.position = {0.1 * static_cast<double>(frame), static_cast<double>(slot), 0.7};
  s.pose.yaw = 0.25 * slot;
  s.box_pose = s.pose;
  s.box_size = {0.08, 0.09, 0.10};
  return s;
}

void report(long frame) {
  const std::string line = std::to_string(frame) + "\n";
  if (::write(1, line.data(), line.size()) < 0) std::exit(3);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s STORE LAST_FRAME OBJECTS\n", argv[0]);
    return 2;
  }
  try {
    const std::string path = argv[1];
    const long last = std::atol(argv[2]);
    const int n = std::atoi(argv[3]);
    anchoring::Blackboard bb(path);
    std::vector<std::string> slots(static_cast<std::size_t>(n));
    for (const auto& s : bb.find()) {
      const long slot = std::lround(s.pose.position.y());
      if (slot >= 0 && slot < n) slots[static_cast<std::size_t>(slot)] = s.symbol;
    }
    long k = 0;
    if (const auto stamp = bb.last_stamp()) k = std::lround(*stamp);  // stamp = k + 1
    for (; k <= last; ++k) {
      anchoring::FrameChanges c;
      c.stamp = static_cast<double>(k) + 1.0;
      int replaced = -1;
      if (k == 0) {
        for (int i = 0; i < n; ++i) c.discovered.push_back(slot_state(i, k));
      } else if (k % 5 == 0) {
        replaced = static_cast<int>((k / 5) % n);
        c.destroyed.push_back(slots[static_cast<std::size_t>(replaced)]);
        c.discovered.push_back(slot_state(replaced, k));
      }
      if (k > 0) {
        for (int i = 0; i < n; ++i) {
          if (i == replaced) continue;
          auto s = slot_state(i, k);
          s.symbol = slots[static_cast<std::size_t>(i)];
          c.updated.push_back(s);
        }
      }
      const auto r = bb.synchronize(c);
      if (!r.rejected.empty()) {
        std::fprintf(stderr, "writer: frame %ld rejected %s\n", k, r.rejected.front().c_str());
        return 1;
      }
      if (k == 0) {
        for (int i = 0; i < n; ++i) slots[static_cast<std::size_t>(i)] = r.discovered[static_cast<std::size_t>(i)];
      } else if (replaced >= 0) {
        slots[static_cast<std::size_t>(replaced)] = r.discovered.front();
      }
      report(k);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "writer: %s\n", e.what());
    return 1;
  }
  return 0;
}
