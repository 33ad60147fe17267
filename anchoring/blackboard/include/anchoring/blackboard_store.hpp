#pragma once
// The embedded database under the blackboard: an SQLite file in WAL mode.
//
// Guarantees (see docs/anchoring/blackboard.md):
// - every write happens inside one transaction (one per frame, one per
//   imported listing); killing the writer at any moment leaves the store at
//   the last committed transaction, never with half an object;
// - a reader in another process sees the state of one committed transaction
//   (each query runs in one read transaction of WAL mode), while a writer
//   keeps writing;
// - nothing is deleted: fluents are inserted and ended, properties appended.
//
// Schema version kVersion. A store of an older version is upgraded when it is
// opened for writing (one transaction; upgrades only add indexes) and read as
// it is when opened read-only. Opening a store of a newer or unknown version,
// or a file that is not a blackboard store, raises StoreError naming the file.
// This class is the storage layer only; the fluent policy (names, thresholds,
// Find) lives in Blackboard.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anchoring/fluent.hpp"

namespace anchoring {

/// A store problem: cannot open, wrong version, not a store, SQLite failure.
class StoreError : public BlackboardError {
 public:
  using BlackboardError::BlackboardError;
};

/// A fluent as stored, with the bookkeeping the store adds.
struct StoredFluent {
  std::int64_t id = 0;  // insertion order; larger = added later
  FluentKind kind = FluentKind::kOther;
  std::string object;                     // symbol of the object it belongs to ("" = none)
  int revision = -1;                      // n of poseMug1_n; -1 when not of that form
  std::int64_t frame = 0;                 // transaction that created it
  std::optional<std::int64_t> end_frame;  // transaction that ended it
  std::vector<double> property_added;     // time each property was added (parallel to fluent.properties)
  Fluent fluent;
};

/// One committed transaction (a frame of the pipeline or an import).
struct FrameRecord {
  std::int64_t id = 0;
  std::optional<double> stamp;  // frame time; empty for an import
  std::string writer;           // Blackboard::Options::writer of the program that wrote it
  std::int64_t started = 0;     // fluents created in it
  std::int64_t ended = 0;       // fluents ended in it
  std::int64_t properties = 0;  // properties added in it
};

class BlackboardStore {
 public:
  static constexpr int kVersion = 2;
  static constexpr const char* kFormat = "context-anchoring-blackboard";

  enum class Mode {
    kReadOnly,   // the file must be a store; no writes
    kReadWrite,  // the file must be a store
    kCreate,     // create the file (or initialise an empty database) if needed
  };
  struct Options {
    Mode mode = Mode::kCreate;
    /// true: fsync at every commit (survives power loss); false: WAL with
    /// synchronous=NORMAL, which survives a killed process but may lose the
    /// last commits on power loss (never corrupts).
    bool full_sync = false;
    /// How long a writer waits for another writer's transaction, ms.
    int busy_timeout_ms = 10000;
  };

  BlackboardStore(const std::string& path, const Options& options);
  ~BlackboardStore();
  BlackboardStore(BlackboardStore&&) noexcept;
  BlackboardStore& operator=(BlackboardStore&&) noexcept;
  BlackboardStore(const BlackboardStore&) = delete;
  BlackboardStore& operator=(const BlackboardStore&) = delete;

  const std::string& path() const;
  bool read_only() const;

  /// Write transaction: begin_write (BEGIN IMMEDIATE, waits for other
  /// writers), the insert/end/append calls, then commit. Destroying the
  /// store or calling rollback before commit discards everything.
  /// begin_write returns the new frame id (recorded at commit).
  std::int64_t begin_write(std::optional<double> stamp, const std::string& writer);
  void commit();
  void rollback();
  bool in_write() const;

  std::int64_t insert_fluent(const Fluent& fluent, FluentKind kind, const std::string& object, int revision);
  void end_fluent(std::int64_t id, double finish_time);
  /// Appends a property at position `ordinal` (the current count) of fluent `id`.
  void append_property(std::int64_t id, int ordinal, const FluentProperty& property, double time);
  /// Next value of a persistent counter (e.g. symbols "mug<N>"), starting at 1.
  std::int64_t next_counter(const std::string& prefix);

  /// Reads. Each call is one consistent snapshot.
  std::vector<StoredFluent> all_fluents() const;
  std::vector<StoredFluent> open_fluents() const;
  std::vector<StoredFluent> fluents_valid_at(double t) const;
  std::vector<StoredFluent> fluents_of_object(const std::string& symbol) const;
  std::vector<StoredFluent> fluents_with_instance(const std::string& instance) const;
  /// Fluents started, ended or given a property in (t1, t2].
  std::vector<StoredFluent> fluents_changed(double t1, double t2) const;
  /// Object main fluents with id > after_id, open now.
  std::vector<StoredFluent> open_objects_after(std::int64_t after_id) const;
  /// Largest revision per object (for naming the next fluents).
  std::vector<std::pair<std::string, int>> max_revisions() const;
  std::vector<FrameRecord> frames() const;
  /// Number of fluents on the store (without reading them).
  std::int64_t fluent_count() const;
  std::optional<FrameRecord> last_frame() const;
  /// Changes whenever another connection commits (PRAGMA data_version).
  std::int64_t data_version() const;

  /// Structural check of the whole store: SQLite's integrity check, every
  /// frame's recorded counts against its rows, every open object with exactly
  /// one open pose, box and box pose, every hasPose / hasBBox reference
  /// resolvable, no fluent finishing before it starts. Returns the problems found (empty = sound).
  std::vector<std::string> check() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anchoring
