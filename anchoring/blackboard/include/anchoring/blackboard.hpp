#pragma once
// The blackboard of object fluents (paper Sections 3 and 4.4): how the
// anchoring system shares its world model with other modules.
//
// Use from the anchoring pipeline, once per frame (step 5 of Section 4.2):
//
//   anchoring::Blackboard bb(path, options);        // opens or creates the store
//   for (auto& s : bb.find()) make_untracked_anchor(s);   // Find, at start-up
//   ... per frame:
//   FrameChanges c;  c.stamp = t;
//   c.discovered = {states of anchors created by Discover (symbol "" = allocate)};
//   c.updated    = {states of anchors changed by Track / Reacquire / recognition};
//   c.destroyed  = {symbols of anchors removed by Destroy};
//   SyncResult r = bb.synchronize(c);   // r.discovered: the symbols given to c.discovered
//   for (auto& s : bb.find()) make_untracked_anchor(s);   // Find: fluents added by others
//
// Fluent semantics (Listing 2):
// - Discover creates the object's main fluent and its Pose, BBox and BBox-pose
//   fluents (revision 0), all open, starting at the stamp.
// - Track / Reacquire: when the pose changed by more than the thresholds, or
//   the state changed at all and `timeout` passed since the object's fluents
//   were last written, the open Pose / BBox / BBox-pose fluents are ended at
//   the stamp, new ones (next revision) start at the stamp and are appended to
//   the main fluent's properties. Otherwise nothing is written.
//   A changed category ends the main fluent and starts a new one with the same
//   symbol and the new class, referencing the current pose and box.
// - Destroy ends the main fluent and its open fluents at the stamp.
// - Nothing is ever deleted. Each synchronize is one store transaction.
//
// Find: `find()` returns every object that is open on the store and that this
// Blackboard has neither written nor returned before: at the first call after
// opening, all objects on the store (so a restarted system continues with the
// same symbols); later, the objects that another program (an import, another
// module writing through this class) added meanwhile.

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "anchoring/blackboard_store.hpp"
#include "anchoring/fluent.hpp"

namespace anchoring {

/// What changed in the world model during one frame.
struct FrameChanges {
  double stamp = 0.0;                   // frame time, seconds, > 0, not before the last frame
  std::vector<ObjectState> discovered;  // new anchors; empty symbol = allocate from the category
  std::vector<ObjectState> updated;     // anchors whose state may have changed
  std::vector<std::string> destroyed;   // symbols of destroyed anchors
};

/// What one synchronize wrote.
struct SyncResult {
  std::vector<std::string> discovered;  // symbol of each FrameChanges::discovered, same order
  int updates_written = 0;              // objects that got new pose/box fluents
  int updates_skipped = 0;              // below threshold and before the timeout
  int categories_changed = 0;           // main fluents ended and restarted with a new class
  int destroyed = 0;                    // objects ended
  std::vector<std::string> rejected;    // updates/destroys of objects not open on the store,
                                        // discoveries of symbols already open
  std::int64_t frame = 0;               // store transaction id
};

/// An object's state over one interval of its history.
struct TrajectoryPoint {
  double start = 0.0;            // state valid from here ...
  std::optional<double> finish;  // ... until here (empty = still valid)
  ObjectState state;
};

/// The changes between two times: fluents started, ended, or given new
/// properties (a main fluent that got a new pose) in (from, to].
struct FluentChanges {
  std::vector<Fluent> started;
  std::vector<Fluent> ended;
  std::vector<Fluent> extended;
};

class Blackboard {
 public:
  struct Options {
    /// Pose change (metres) above which Track / Reacquire write new fluents:
    /// position of the object pose or of the box centre, or a box side length.
    double position_threshold = 0.02;
    /// Orientation change (radians; roll, pitch or yaw of either pose) above
    /// which new fluents are written.
    double angle_threshold = 0.1;
    /// Seconds after the last write of an object's fluents after which any
    /// change, however small, is written. <= 0 disables the timeout.
    double timeout = 5.0;
    /// Name recorded with every transaction of this program.
    std::string writer = "anchoring";
    /// How the store is opened (read-only for query programs).
    BlackboardStore::Options store;
  };

  /// Opens (or creates, per options.store.mode) the store at `path`.
  /// Throws StoreError (wrong version, not a store) or std::invalid_argument
  /// naming a bad option field.
  Blackboard(const std::string& path, const Options& options);
  explicit Blackboard(const std::string& path) : Blackboard(path, Options{}) {}

  /// Step 5 of Section 4.2: writes one frame's changes in one transaction.
  /// Throws BlackboardError when the stamp is not > 0 or is before the last
  /// frame on the store, or when the store is read-only.
  SyncResult synchronize(const FrameChanges& changes);

  /// Find: objects on the store unknown to this Blackboard (see above).
  std::vector<ObjectState> find();

  /// Queries. Objects valid at t (start <= t < finish).
  std::vector<ObjectState> objects_at(double t) const;
  /// Objects whose main fluent is open now.
  std::vector<ObjectState> current_objects() const;
  /// The object's state over time: one point per change, in time order.
  /// Empty when the symbol was never on the store.
  std::vector<TrajectoryPoint> history(const std::string& symbol) const;
  /// All fluents of an object (main, poses, boxes), in insertion order.
  std::vector<Fluent> fluents_of(const std::string& symbol) const;
  /// Fluents that changed in (from, to].
  FluentChanges changes(double from, double to) const;
  /// Every fluent on the store, in insertion order (for export).
  std::vector<Fluent> all_fluents() const;

  /// Adds external knowledge (e.g. an imported listing) in one transaction.
  /// Fluents may be open or already ended; references (hasPose, hasBBox)
  /// must name fluents of the same batch or already on the store.
  /// Throws BlackboardError naming the fluent when an instance is already
  /// open on the store or a reference cannot be resolved. Returns the frame id.
  std::int64_t add_fluents(const std::vector<Fluent>& fluents);

  /// The time of the last frame written (by anyone), if any.
  std::optional<double> last_stamp() const;
  const BlackboardStore& store() const { return store_; }
  const Options& options() const { return options_; }

 private:
  // One open object as last written: the ids of its open fluents.
  struct Record {
    std::int64_t main_id = 0;
    int main_properties = 0;   // property count of the main fluent
    std::int64_t pose_id = 0;  // 0 = none open
    std::int64_t box_id = 0;
    std::int64_t box_pose_id = 0;
    std::string pose_instance;  // names the main fluent references
    std::string box_instance;
    ObjectState written;      // state the open fluents describe
    double written_at = 0.0;  // start time of the open pose fluent
  };
  void reload_cache();
  void refresh_if_changed();
  std::string allocate_symbol(const std::string& category);
  bool needs_update(const Record& r, const ObjectState& s, double stamp) const;

  Options options_;
  BlackboardStore store_;
  std::vector<Record> records_;
  std::unordered_map<std::string, std::size_t> index_;  // symbol -> records_
  std::unordered_map<std::string, int> revisions_;      // symbol -> largest revision used
  std::unordered_set<std::string> known_;               // symbols written or returned by find()
  std::int64_t find_cursor_ = 0;
  std::int64_t data_version_ = 0;
};

/// The fluent state of an object at time t, from its fluents (any order):
/// the main fluent valid at t and the Pose / BBox / BBox-pose fluents it
/// references that are valid at t (the latest reference wins). Empty when no
/// main fluent of `symbol` is valid at t.
std::optional<ObjectState> reconstruct_object(const std::string& symbol, const std::vector<Fluent>& fluents, double t);

}  // namespace anchoring
