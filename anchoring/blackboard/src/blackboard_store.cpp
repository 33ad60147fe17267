#include "anchoring/blackboard_store.hpp"

#include <sqlite3.h>

#include <array>
#include <cassert>
#include <filesystem>
#include <functional>
#include <map>
#include <unordered_map>
#include <utility>

namespace anchoring {

namespace detail {
namespace {

// The schema of the current version (BlackboardStore::kVersion). Open
// fluents have finish_time NULL; the partial unique index keeps at most one
// open fluent per instance name. fluent_frame, fluent_end_frame and
// property_frame (version 2) serve check()'s per-transaction counts.
constexpr const char* kSchema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL) WITHOUT ROWID;
CREATE TABLE frame(
  id INTEGER PRIMARY KEY,
  stamp REAL,
  writer TEXT NOT NULL,
  started INTEGER NOT NULL,
  ended INTEGER NOT NULL,
  properties INTEGER NOT NULL);
CREATE TABLE fluent(
  id INTEGER PRIMARY KEY,
  class TEXT NOT NULL,
  instance TEXT NOT NULL,
  kind INTEGER NOT NULL,
  object TEXT NOT NULL,
  revision INTEGER NOT NULL,
  start_time REAL NOT NULL,
  finish_time REAL,
  frame INTEGER NOT NULL,
  end_frame INTEGER);
CREATE INDEX fluent_object ON fluent(object, kind);
CREATE INDEX fluent_instance ON fluent(instance);
CREATE INDEX fluent_start ON fluent(start_time);
CREATE INDEX fluent_finish ON fluent(finish_time);
CREATE UNIQUE INDEX fluent_open_instance ON fluent(instance) WHERE finish_time IS NULL;
CREATE INDEX fluent_frame ON fluent(frame);
CREATE INDEX fluent_end_frame ON fluent(end_frame) WHERE end_frame IS NOT NULL;
CREATE TABLE property(
  fluent INTEGER NOT NULL,
  ordinal INTEGER NOT NULL,
  name TEXT NOT NULL,
  type TEXT NOT NULL,
  num REAL,
  txt TEXT,
  added_time REAL NOT NULL,
  frame INTEGER NOT NULL,
  PRIMARY KEY(fluent, ordinal)) WITHOUT ROWID;
CREATE INDEX property_added ON property(added_time);
CREATE INDEX property_frame ON property(frame);
CREATE TABLE counter(prefix TEXT PRIMARY KEY, next INTEGER NOT NULL) WITHOUT ROWID;
)sql";

// What upgrades a store of version v to v + 1, at kMigrations[v - 1]. A
// migration only adds (indexes, tables); every store of an older version is
// also readable as it is.
constexpr std::array<const char*, 1> kMigrations = {
    // 1 -> 2: indexes for the per-transaction counts of check().
    R"sql(
CREATE INDEX IF NOT EXISTS fluent_frame ON fluent(frame);
CREATE INDEX IF NOT EXISTS fluent_end_frame ON fluent(end_frame) WHERE end_frame IS NOT NULL;
CREATE INDEX IF NOT EXISTS property_frame ON property(frame);
)sql",
};
static_assert(kMigrations.size() == BlackboardStore::kVersion - 1);

constexpr const char* kFluentColumns =
    "f.id, f.class, f.instance, f.kind, f.object, f.revision, f.start_time, f.finish_time, "
    "f.frame, f.end_frame, p.name, p.type, p.num, p.txt, p.added_time";

}  // namespace

// A prepared statement; reset on every use.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw StoreError(path + ": " + sqlite3_errmsg(db) + " (preparing: " + sql + ")");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    next_ = 1;
    return *this;
  }
  Statement& bind(std::int64_t v) {
    sqlite3_bind_int64(stmt_, next_++, v);
    return *this;
  }
  Statement& bind(int v) { return bind(static_cast<std::int64_t>(v)); }
  Statement& bind(double v) {
    sqlite3_bind_double(stmt_, next_++, v);
    return *this;
  }
  Statement& bind(const std::string& v) {
    sqlite3_bind_text(stmt_, next_++, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind_null() {
    sqlite3_bind_null(stmt_, next_++);
    return *this;
  }
  template <class T>
  Statement& bind(const std::optional<T>& v) {
    return v ? bind(*v) : bind_null();
  }
  /// True while a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreError(path_ + ": " + sqlite3_errmsg(db_));
  }
  void run() {
    while (step()) {}
  }
  bool is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
             : std::string();
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string path_;
  int next_ = 1;
};

}  // namespace detail

using detail::Statement;

struct BlackboardStore::Impl {
  std::string path;
  Options options;
  sqlite3* db = nullptr;
  std::unordered_map<std::string, std::unique_ptr<Statement>> statements;
  bool in_write = false;
  std::int64_t frame = 0;
  std::optional<double> frame_stamp;
  std::string frame_writer;
  std::int64_t started = 0, ended = 0, properties = 0;

  ~Impl() {
    statements.clear();
    if (db) {
      if (in_write) sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      sqlite3_close_v2(db);
    }
  }

  Statement& sql(const std::string& text) {
    auto it = statements.find(text);
    if (it == statements.end()) {
      it = statements.emplace(text, std::make_unique<Statement>(db, text, path)).first;
    }
    return it->second->reset();
  }
  void exec(const char* text) {
    char* err = nullptr;
    if (sqlite3_exec(db, text, nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = err ? err : sqlite3_errmsg(db);
      sqlite3_free(err);
      throw StoreError(path + ": " + msg);
    }
  }
  // Runs `f` inside one read transaction so that its statements see one
  // snapshot; inside a write transaction the write's view is used.
  template <class F>
  auto read(F&& f) {
    if (in_write) return f();
    exec("BEGIN");
    try {
      auto r = f();
      exec("COMMIT");
      return r;
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

  std::vector<StoredFluent> load(const std::string& where, const std::function<void(Statement&)>& binder) {
    Statement& s =
        sql(std::string("SELECT ") + detail::kFluentColumns +
            " FROM fluent f LEFT JOIN property p ON p.fluent = f.id WHERE " + where + " ORDER BY f.id, p.ordinal");
    binder(s);
    std::vector<StoredFluent> out;
    while (s.step()) {
      const std::int64_t id = s.integer(0);
      if (out.empty() || out.back().id != id) {
        StoredFluent sf;
        sf.id = id;
        sf.fluent.class_name = s.text(1);
        sf.fluent.instance = s.text(2);
        sf.kind = static_cast<FluentKind>(s.integer(3));
        sf.object = s.text(4);
        sf.revision = static_cast<int>(s.integer(5));
        sf.fluent.start_time = s.real(6);
        if (!s.is_null(7)) sf.fluent.finish_time = s.real(7);
        sf.frame = s.integer(8);
        if (!s.is_null(9)) sf.end_frame = s.integer(9);
        out.push_back(std::move(sf));
      }
      if (s.is_null(10)) continue;  // fluent without properties
      FluentProperty p;
      p.name = s.text(10);
      p.type = s.text(11);
      if (!s.is_null(12)) {
        p.value = s.real(12);
      } else {
        p.value = s.text(13);
      }
      out.back().fluent.properties.push_back(std::move(p));
      out.back().property_added.push_back(s.real(14));
    }
    return out;
  }

  void open() {
    namespace fs = std::filesystem;
    const bool exists = fs::exists(path);
    if (!exists && options.mode != Mode::kCreate) {
      throw StoreError(path + ": no such blackboard store");
    }
    int flags = SQLITE_OPEN_NOMUTEX;
    flags |= options.mode == Mode::kReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
    if (options.mode == Mode::kCreate) flags |= SQLITE_OPEN_CREATE;
    if (sqlite3_open_v2(path.c_str(), &db, flags, nullptr) != SQLITE_OK) {
      const std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
      throw StoreError(path + ": cannot open blackboard store: " + msg);
    }
    sqlite3_busy_timeout(db, options.busy_timeout_ms);
    sqlite3_extended_result_codes(db, 1);

    // A file that is not SQLite fails on its first read.
    std::int64_t tables = 0;
    bool has_meta = false;
    try {
      Statement& s = sql("SELECT name FROM sqlite_master WHERE type = 'table'");
      while (s.step()) {
        ++tables;
        if (s.text(0) == "meta") has_meta = true;
      }
    } catch (const StoreError& e) {
      throw StoreError(path + ": not a blackboard store (" + sqlite3_errmsg(db) + ")");
    }
    if (tables == 0 && options.mode == Mode::kCreate) {
      create_schema();
    } else if (!has_meta) {
      throw StoreError(path + ": not a blackboard store (an SQLite database without its meta table)");
    }
    const int version = check_version();
    if (options.mode != Mode::kReadOnly) {
      exec("PRAGMA journal_mode=WAL");
      exec(options.full_sync ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
      if (version < kVersion) upgrade();
    }
  }

  // Brings a store of an older version to kVersion in one transaction (a
  // concurrent opener may have done it meanwhile: the version is read again).
  void upgrade() {
    exec("BEGIN IMMEDIATE");
    try {
      for (int v = check_version(); v < kVersion; ++v) {
        exec(detail::kMigrations[static_cast<std::size_t>(v - 1)]);
      }
      sql("UPDATE meta SET value = ? WHERE key = 'version'").bind(std::to_string(kVersion)).run();
      exec("COMMIT");
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

  void create_schema() {
    exec("PRAGMA journal_mode=WAL");
    exec("BEGIN IMMEDIATE");
    try {
      // Another process may have created it meanwhile.
      Statement& c = sql("SELECT count(*) FROM sqlite_master WHERE type = 'table'");
      c.step();
      const bool empty = c.integer(0) == 0;
      c.reset();
      if (empty) {
        exec(detail::kSchema);
        sql("INSERT INTO meta(key, value) VALUES ('format', ?)").bind(std::string(kFormat)).run();
        sql("INSERT INTO meta(key, value) VALUES ('version', ?)").bind(std::to_string(kVersion)).run();
      }
      exec("COMMIT");
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

  // The store's version, 1 to kVersion; anything else raises StoreError.
  int check_version() {
    std::string format, version;
    Statement& s = sql("SELECT key, value FROM meta");
    while (s.step()) {
      if (s.text(0) == "format") format = s.text(1);
      if (s.text(0) == "version") version = s.text(1);
    }
    if (format != kFormat) {
      throw StoreError(path + ": not a blackboard store (meta format is '" + format + "', expected '" + kFormat + "')");
    }
    for (int v = 1; v <= kVersion; ++v) {
      if (version == std::to_string(v)) return v;
    }
    throw StoreError(path + ": blackboard store version " + (version.empty() ? "?" : version) +
                     ", this program reads versions 1 to " + std::to_string(kVersion));
  }
};

BlackboardStore::BlackboardStore(const std::string& path, const Options& options) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->options = options;
  impl_->open();
}

BlackboardStore::~BlackboardStore() = default;
BlackboardStore::BlackboardStore(BlackboardStore&&) noexcept = default;
BlackboardStore& BlackboardStore::operator=(BlackboardStore&&) noexcept = default;

const std::string& BlackboardStore::path() const { return impl_->path; }
bool BlackboardStore::read_only() const { return impl_->options.mode == Mode::kReadOnly; }
bool BlackboardStore::in_write() const { return impl_->in_write; }

std::int64_t BlackboardStore::begin_write(std::optional<double> stamp, const std::string& writer) {
  if (read_only()) throw StoreError(impl_->path + ": store opened read-only");
  assert(!impl_->in_write);
  impl_->exec("BEGIN IMMEDIATE");
  impl_->in_write = true;
  try {
    Statement& s = impl_->sql("SELECT coalesce(max(id), 0) FROM frame");
    s.step();
    impl_->frame = s.integer(0) + 1;
    s.reset();
  } catch (...) {
    rollback();
    throw;
  }
  impl_->frame_stamp = stamp;
  impl_->frame_writer = writer;
  impl_->started = impl_->ended = impl_->properties = 0;
  return impl_->frame;
}

void BlackboardStore::commit() {
  assert(impl_->in_write);
  try {
    impl_
        ->sql(
            "INSERT INTO frame(id, stamp, writer, started, ended, properties) "
            "VALUES (?, ?, ?, ?, ?, ?)")
        .bind(impl_->frame)
        .bind(impl_->frame_stamp)
        .bind(impl_->frame_writer)
        .bind(impl_->started)
        .bind(impl_->ended)
        .bind(impl_->properties)
        .run();
    impl_->exec("COMMIT");
  } catch (...) {
    rollback();
    throw;
  }
  impl_->in_write = false;
}

void BlackboardStore::rollback() {
  if (!impl_->in_write) return;
  sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
  impl_->in_write = false;
}

std::int64_t BlackboardStore::insert_fluent(const Fluent& f, FluentKind kind, const std::string& object, int revision) {
  assert(impl_->in_write);
  Statement& s = impl_->sql(
      "INSERT INTO fluent(class, instance, kind, object, revision, start_time, finish_time, frame, "
      "end_frame) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.bind(f.class_name)
      .bind(f.instance)
      .bind(static_cast<int>(kind))
      .bind(object)
      .bind(revision)
      .bind(f.start_time)
      .bind(f.finish_time)
      .bind(impl_->frame)
      .bind(f.finish_time ? std::optional<std::int64_t>(impl_->frame) : std::nullopt);
  try {
    s.run();
  } catch (const StoreError&) {
    if (sqlite3_extended_errcode(impl_->db) == SQLITE_CONSTRAINT_UNIQUE) {
      throw BlackboardError("fluent '" + f.instance + "' is already open on the store " + impl_->path);
    }
    throw;
  }
  const std::int64_t id = sqlite3_last_insert_rowid(impl_->db);
  ++impl_->started;
  if (f.finish_time) ++impl_->ended;
  for (std::size_t i = 0; i < f.properties.size(); ++i) {
    append_property(id, static_cast<int>(i), f.properties[i], f.start_time);
  }
  return id;
}

void BlackboardStore::end_fluent(std::int64_t id, double finish_time) {
  assert(impl_->in_write);
  impl_->sql("UPDATE fluent SET finish_time = ?, end_frame = ? WHERE id = ? AND finish_time IS NULL")
      .bind(finish_time)
      .bind(impl_->frame)
      .bind(id)
      .run();
  if (sqlite3_changes(impl_->db) == 1) ++impl_->ended;
}

void BlackboardStore::append_property(std::int64_t id, int ordinal, const FluentProperty& p, double time) {
  assert(impl_->in_write);
  Statement& s = impl_->sql(
      "INSERT INTO property(fluent, ordinal, name, type, num, txt, added_time, frame) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  s.bind(id).bind(ordinal).bind(p.name).bind(p.type);
  if (p.is_number()) {
    s.bind(p.number()).bind_null();
  } else {
    s.bind_null().bind(p.text());
  }
  s.bind(time).bind(impl_->frame).run();
  ++impl_->properties;
}

std::int64_t BlackboardStore::next_counter(const std::string& prefix) {
  assert(impl_->in_write);
  Statement& s = impl_->sql("SELECT next FROM counter WHERE prefix = ?");
  s.bind(prefix);
  std::int64_t n = 1;
  if (s.step()) n = s.integer(0);
  s.reset();
  impl_->sql("INSERT OR REPLACE INTO counter(prefix, next) VALUES (?, ?)").bind(prefix).bind(n + 1).run();
  return n;
}

std::vector<StoredFluent> BlackboardStore::all_fluents() const {
  return impl_->read([&] { return impl_->load("1", [](Statement&) {}); });
}

std::vector<StoredFluent> BlackboardStore::open_fluents() const {
  return impl_->read([&] { return impl_->load("f.finish_time IS NULL", [](Statement&) {}); });
}

std::vector<StoredFluent> BlackboardStore::fluents_valid_at(double t) const {
  return impl_->read([&] {
    return impl_->load("f.start_time <= ? AND (f.finish_time IS NULL OR f.finish_time > ?)",
                       [t](Statement& s) { s.bind(t).bind(t); });
  });
}

std::vector<StoredFluent> BlackboardStore::fluents_of_object(const std::string& symbol) const {
  return impl_->read([&] { return impl_->load("f.object = ?", [&symbol](Statement& s) { s.bind(symbol); }); });
}

std::vector<StoredFluent> BlackboardStore::fluents_with_instance(const std::string& instance) const {
  return impl_->read([&] { return impl_->load("f.instance = ?", [&instance](Statement& s) { s.bind(instance); }); });
}

std::vector<StoredFluent> BlackboardStore::fluents_changed(double t1, double t2) const {
  return impl_->read([&] {
    return impl_->load(
        "(f.start_time > ? AND f.start_time <= ?) OR (f.finish_time > ? AND f.finish_time <= ?) "
        "OR f.id IN (SELECT fluent FROM property WHERE added_time > ? AND added_time <= ?)",
        [t1, t2](Statement& s) { s.bind(t1).bind(t2).bind(t1).bind(t2).bind(t1).bind(t2); });
  });
}

std::vector<StoredFluent> BlackboardStore::open_objects_after(std::int64_t after_id) const {
  return impl_->read([&] {
    return impl_->load("f.id > ? AND f.kind = 0 AND f.finish_time IS NULL",
                       [after_id](Statement& s) { s.bind(after_id); });
  });
}

std::vector<std::pair<std::string, int>> BlackboardStore::max_revisions() const {
  return impl_->read([&] {
    std::vector<std::pair<std::string, int>> out;
    Statement& s = impl_->sql("SELECT object, max(revision) FROM fluent WHERE object != '' GROUP BY object");
    while (s.step()) out.emplace_back(s.text(0), static_cast<int>(s.integer(1)));
    return out;
  });
}

namespace {

FrameRecord frame_row(const Statement& s) {
  FrameRecord r;
  r.id = s.integer(0);
  if (!s.is_null(1)) r.stamp = s.real(1);
  r.writer = s.text(2);
  r.started = s.integer(3);
  r.ended = s.integer(4);
  r.properties = s.integer(5);
  return r;
}

}  // namespace

std::vector<FrameRecord> BlackboardStore::frames() const {
  return impl_->read([&] {
    std::vector<FrameRecord> out;
    Statement& s = impl_->sql("SELECT id, stamp, writer, started, ended, properties FROM frame ORDER BY id");
    while (s.step()) out.push_back(frame_row(s));
    return out;
  });
}

std::int64_t BlackboardStore::fluent_count() const {
  return impl_->read([&] {
    Statement& s = impl_->sql("SELECT count(*) FROM fluent");
    s.step();
    const std::int64_t n = s.integer(0);
    s.reset();
    return n;
  });
}

std::optional<FrameRecord> BlackboardStore::last_frame() const {
  return impl_->read([&] {
    std::optional<FrameRecord> out;
    Statement& s = impl_->sql(
        "SELECT id, stamp, writer, started, ended, properties FROM frame WHERE stamp IS NOT NULL "
        "ORDER BY id DESC LIMIT 1");
    if (s.step()) out = frame_row(s);
    s.reset();
    return out;
  });
}

std::int64_t BlackboardStore::data_version() const {
  Statement& s = impl_->sql("PRAGMA data_version");
  s.step();
  const std::int64_t v = s.integer(0);
  s.reset();
  return v;
}

std::vector<std::string> BlackboardStore::check() const {
  return impl_->read([&] {
    std::vector<std::string> problems;
    {
      Statement& s = impl_->sql("PRAGMA integrity_check");
      while (s.step()) {
        if (s.text(0) != "ok") problems.push_back("sqlite: " + s.text(0));
      }
    }
    // Every frame's counts against its rows: three grouped counts, each one
    // pass over an index in frame order, merged with the frames in id order
    // (linear; a correlated count per frame would scan per frame without the
    // indexes of version 2).
    {
      std::vector<FrameRecord> recorded;
      {
        Statement& s = impl_->sql("SELECT id, stamp, writer, started, ended, properties FROM frame ORDER BY id");
        while (s.step()) recorded.push_back(frame_row(s));
      }
      auto grouped = [&](const char* text) {
        std::vector<std::pair<std::int64_t, std::int64_t>> out;  // (frame, rows), by frame
        Statement& s = impl_->sql(text);
        while (s.step()) out.emplace_back(s.integer(0), s.integer(1));
        return out;
      };
      const auto started = grouped("SELECT frame, count(*) FROM fluent GROUP BY frame ORDER BY frame");
      const auto ended = grouped(
          "SELECT end_frame, count(*) FROM fluent WHERE end_frame IS NOT NULL GROUP BY end_frame "
          "ORDER BY end_frame");
      const auto properties = grouped("SELECT frame, count(*) FROM property GROUP BY frame ORDER BY frame");
      // The rows of frame `id` in a grouped count, advancing its cursor.
      auto rows_of = [](const std::vector<std::pair<std::int64_t, std::int64_t>>& counts, std::size_t& at,
                        std::int64_t id) -> std::int64_t {
        while (at < counts.size() && counts[at].first < id) ++at;
        return at < counts.size() && counts[at].first == id ? counts[at].second : 0;
      };
      std::size_t si = 0, ei = 0, pi = 0;
      for (const FrameRecord& fr : recorded) {
        const std::int64_t s = rows_of(started, si, fr.id);
        const std::int64_t e = rows_of(ended, ei, fr.id);
        const std::int64_t p = rows_of(properties, pi, fr.id);
        if (fr.started != s || fr.ended != e || fr.properties != p) {
          problems.push_back("frame " + std::to_string(fr.id) + ": recorded " + std::to_string(fr.started) + "/" +
                             std::to_string(fr.ended) + "/" + std::to_string(fr.properties) +
                             " started/ended/properties, found " + std::to_string(s) + "/" + std::to_string(e) + "/" +
                             std::to_string(p));
        }
      }
      Statement& orphans = impl_->sql(
          "SELECT count(*) FROM fluent WHERE frame NOT IN (SELECT id FROM frame) OR "
          "(end_frame IS NOT NULL AND end_frame NOT IN (SELECT id FROM frame))");
      orphans.step();
      if (orphans.integer(0) != 0) {
        problems.push_back(std::to_string(orphans.integer(0)) + " fluents of uncommitted frames");
      }
      orphans.reset();
    }
    const auto all = impl_->load("1", [](Statement&) {});
    std::map<std::string, std::vector<const StoredFluent*>> by_instance;
    for (const auto& sf : all) by_instance[sf.fluent.instance].push_back(&sf);
    std::map<std::string, std::array<int, 4>> open_parts;  // object -> open main/pose/box/box pose
    for (const auto& sf : all) {
      const Fluent& f = sf.fluent;
      if (f.finish_time && *f.finish_time < f.start_time) {
        problems.push_back("fluent " + f.instance + ": finishes before it starts");
      }
      if (sf.kind == FluentKind::kObject || sf.kind == FluentKind::kBox) {
        for (const auto& q : f.properties) {
          if ((q.name == "hasPose" || q.name == "hasBBox") && !q.is_number() &&
              by_instance.find(q.text()) == by_instance.end()) {
            problems.push_back("fluent " + f.instance + ": " + q.name + " refers to unknown '" + q.text() + "'");
          }
        }
      }
      if (f.is_open() && sf.kind != FluentKind::kOther && !sf.object.empty()) {
        ++open_parts[sf.object][static_cast<int>(sf.kind)];
      }
    }
    for (const auto& [object, n] : open_parts) {
      if (n[0] > 1) problems.push_back("object " + object + ": several open main fluents");
      if (n[0] == 0 && (n[1] + n[2] + n[3]) > 0) {
        problems.push_back("object " + object + ": open pose or box fluents of an ended object");
      }
      for (int k = 1; k < 4; ++k) {
        if (n[k] > 1) problems.push_back("object " + object + ": several open fluents of one kind");
      }
      if (n[0] == 1 && (n[1] != n[2] || n[2] != n[3])) {
        problems.push_back("object " + object + ": half-written (open pose/box/box pose " + std::to_string(n[1]) + "/" +
                           std::to_string(n[2]) + "/" + std::to_string(n[3]) + ")");
      }
    }
    return problems;
  });
}

}  // namespace anchoring
