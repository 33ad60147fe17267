#pragma once
// Where the run driver reads a recording from. RecordingReader (the
// `recording` part) reads a recording directory; another source (an importer,
// a test's list of frames) only has to give the same three things.

#include <optional>

#include "anchoring/recording.hpp"
#include "features/organized_cloud.hpp"

namespace anchoring {

class RecordingSource {
 public:
  virtual ~RecordingSource() = default;

  /// The recording's header (its camera decides whether clouds are loaded).
  virtual const RecordingHeader& header() const = 0;

  /// The next item in recording order, or empty at the end.
  virtual std::optional<RecordingItem> next() = 0;

  /// The organized cloud `frame` references; called only for a frame that has
  /// one, right after next() returned it.
  virtual features::OrganizedCloud load_cloud(const Frame& frame) const = 0;
};

}  // namespace anchoring
