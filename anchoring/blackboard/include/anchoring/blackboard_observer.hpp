#pragma once
// The run observer that keeps a blackboard in step with the world model; it
// lives with the blackboard so that the pipeline (core) never links SQLite.
//
//   Blackboard board(store);
//   BlackboardObserver sync(board);
//   RunObserver* observers[] = {&sync};
//   run_recording(reader, system, observers);

#include <cstdint>

#include "anchoring/run_driver.hpp"

namespace anchoring {

class Blackboard;

/// Keeps a blackboard in step with the world model (Section 4.4): per frame,
/// Discover creates the object's fluents, Track / Reacquire / Relabel update
/// them, Destroy ends them, and Merge ends the merged anchor's fluents and
/// updates the kept one's. One store transaction per frame.
class BlackboardObserver : public RunObserver {
 public:
  /// `blackboard` must outlive the observer.
  explicit BlackboardObserver(Blackboard& blackboard);
  void on_frame(std::int64_t frame_index, const Frame& frame, const FrameResult& result,
                const AnchoringSystem& system) override;

 private:
  Blackboard& blackboard_;
};

}  // namespace anchoring
