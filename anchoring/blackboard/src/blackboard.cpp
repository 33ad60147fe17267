#include "anchoring/blackboard.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

namespace anchoring {

namespace detail {
namespace {

constexpr double kNow = std::numeric_limits<double>::infinity();

double angle_difference(double a, double b) {
  double d = std::fmod(a - b, 2.0 * std::numbers::pi);
  if (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
  if (d < -std::numbers::pi) d += 2.0 * std::numbers::pi;
  return std::abs(d);
}

double max_angle_difference(const Pose& a, const Pose& b) {
  return std::max(
      {angle_difference(a.roll, b.roll), angle_difference(a.pitch, b.pitch), angle_difference(a.yaw, b.yaw)});
}

// The revision n when `instance` is the pose / box / box-pose name of
// `object` with revision n, else -1.
int parse_revision(const std::string& instance, const std::string& object, FluentKind kind) {
  const auto us = instance.rfind('_');
  if (object.empty() || us == std::string::npos || us + 1 >= instance.size()) return -1;
  int n = 0;
  for (std::size_t i = us + 1; i < instance.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(instance[i])) || n > 1000000) return -1;
    n = n * 10 + (instance[i] - '0');
  }
  std::string expected;
  if (kind == FluentKind::kPose) expected = pose_name(object, n);
  if (kind == FluentKind::kBox) expected = box_name(object, n);
  if (kind == FluentKind::kBoxPose) expected = box_pose_name(object, n);
  return expected == instance ? n : -1;
}

std::string symbol_prefix(const std::string& category) {
  std::string p;
  for (char c : category) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      p += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  return p.empty() ? "object" : p;
}

std::string time_text(double t) {
  std::string s = std::to_string(t);
  return s;
}

}  // namespace
}  // namespace detail

std::optional<ObjectState> reconstruct_object(const std::string& symbol, const std::vector<Fluent>& fluents, double t) {
  std::unordered_multimap<std::string, const Fluent*> by_instance;
  by_instance.reserve(fluents.size());
  for (const auto& f : fluents) by_instance.emplace(f.instance, &f);
  auto valid = [&](const std::string& instance) -> const Fluent* {
    const Fluent* best = nullptr;
    auto [b, e] = by_instance.equal_range(instance);
    for (auto it = b; it != e; ++it) {
      if (it->second->valid_at(t) && (!best || it->second->start_time >= best->start_time)) {
        best = it->second;
      }
    }
    return best;
  };
  // The latest referenced fluent valid at t.
  auto latest = [&](const Fluent& f, const std::string& property) -> const Fluent* {
    const auto refs = f.references(property);
    for (auto it = refs.rbegin(); it != refs.rend(); ++it) {
      if (const Fluent* r = valid(*it)) return r;
    }
    return nullptr;
  };
  const Fluent* main = valid(symbol);
  if (!main) return std::nullopt;
  ObjectState s;
  s.symbol = symbol;
  s.category = main->class_name;
  if (const Fluent* pose = latest(*main, "hasPose")) s.pose = pose_of(*pose);
  if (const Fluent* box = latest(*main, "hasBBox")) {
    s.box_size = {box->number_or("hasXSize"), box->number_or("hasYSize"), box->number_or("hasZSize")};
    if (const Fluent* bp = latest(*box, "hasPose")) s.box_pose = pose_of(*bp);
  }
  return s;
}

namespace {

void validate(const Blackboard::Options& o) {
  auto nonneg = [](double v, const char* name) {
    if (!std::isfinite(v) || v < 0.0) {
      throw std::invalid_argument(std::string("Blackboard::Options::") + name + " must be a finite number >= 0, got " +
                                  std::to_string(v));
    }
  };
  nonneg(o.position_threshold, "position_threshold");
  nonneg(o.angle_threshold, "angle_threshold");
  if (std::isnan(o.timeout)) throw std::invalid_argument("Blackboard::Options::timeout is NaN");
  if (o.writer.empty()) throw std::invalid_argument("Blackboard::Options::writer must not be empty");
}

std::vector<Fluent> plain(std::vector<StoredFluent>&& stored) {
  std::vector<Fluent> out;
  out.reserve(stored.size());
  for (auto& s : stored) out.push_back(std::move(s.fluent));
  return out;
}

// Object states at t from stored fluents of any number of objects.
std::vector<ObjectState> objects_from(std::vector<StoredFluent>&& stored, double t) {
  std::unordered_map<std::string, std::vector<Fluent>> groups;
  std::vector<std::string> order;  // objects in order of their main fluent
  for (auto& sf : stored) {
    if (sf.object.empty()) continue;
    if (sf.kind == FluentKind::kObject) order.push_back(sf.object);
    groups[sf.object].push_back(std::move(sf.fluent));
  }
  std::vector<ObjectState> out;
  for (const auto& symbol : order) {
    if (auto s = reconstruct_object(symbol, groups[symbol], t)) out.push_back(std::move(*s));
  }
  // A symbol whose main fluent was restarted (new category) appears once.
  std::vector<ObjectState> unique;
  for (auto& s : out) {
    const bool seen =
        std::any_of(unique.begin(), unique.end(), [&](const ObjectState& u) { return u.symbol == s.symbol; });
    if (!seen) unique.push_back(std::move(s));
  }
  return unique;
}

}  // namespace

Blackboard::Blackboard(const std::string& path, const Options& options)
    : options_((validate(options), options)), store_(path, options.store) {
  reload_cache();
  data_version_ = store_.data_version();
}

void Blackboard::reload_cache() {
  records_.clear();
  index_.clear();
  revisions_.clear();
  for (const auto& [object, rev] : store_.max_revisions()) revisions_[object] = rev;

  auto open = store_.open_fluents();
  std::unordered_map<std::string, std::vector<Fluent>> groups;
  std::unordered_map<std::string, std::vector<std::size_t>> parts;  // object -> indices into open
  for (std::size_t i = 0; i < open.size(); ++i) {
    if (open[i].object.empty()) continue;
    groups[open[i].object].push_back(open[i].fluent);
    parts[open[i].object].push_back(i);
  }
  for (const auto& sf : open) {
    if (sf.kind != FluentKind::kObject || index_.count(sf.object)) continue;
    Record r;
    r.main_id = sf.id;
    r.main_properties = static_cast<int>(sf.fluent.properties.size());
    r.written.symbol = sf.object;
    r.written.category = sf.fluent.class_name;
    r.written_at = sf.fluent.start_time;
    for (const std::size_t j : parts[sf.object]) {
      const StoredFluent& part = open[j];
      if (part.kind == FluentKind::kPose) {
        r.pose_id = part.id;
        r.pose_instance = part.fluent.instance;
        r.written_at = part.fluent.start_time;
      } else if (part.kind == FluentKind::kBox) {
        r.box_id = part.id;
        r.box_instance = part.fluent.instance;
      } else if (part.kind == FluentKind::kBoxPose) {
        r.box_pose_id = part.id;
      }
    }
    if (auto s = reconstruct_object(sf.object, groups[sf.object], detail::kNow)) r.written = *s;
    index_[sf.object] = records_.size();
    records_.push_back(std::move(r));
  }
}

void Blackboard::refresh_if_changed() {
  const std::int64_t v = store_.data_version();
  if (v != data_version_) {
    reload_cache();
    data_version_ = v;
  }
}

std::string Blackboard::allocate_symbol(const std::string& category) {
  const std::string prefix = detail::symbol_prefix(category);
  for (;;) {
    const std::string symbol = prefix + std::to_string(store_.next_counter(prefix));
    if (!index_.count(symbol) && !revisions_.count(symbol) && store_.fluents_with_instance(symbol).empty()) {
      return symbol;
    }
  }
}

bool Blackboard::needs_update(const Record& r, const ObjectState& s, double stamp) const {
  const ObjectState& w = r.written;
  const double dp =
      std::max({(s.pose.position - w.pose.position).norm(), (s.box_pose.position - w.box_pose.position).norm(),
                (s.box_size - w.box_size).cwiseAbs().maxCoeff()});
  const double da =
      std::max(detail::max_angle_difference(s.pose, w.pose), detail::max_angle_difference(s.box_pose, w.box_pose));
  if (dp > options_.position_threshold || da > options_.angle_threshold) return true;
  const bool changed = !(s.pose == w.pose) || !(s.box_pose == w.box_pose) || s.box_size != w.box_size;
  return changed && options_.timeout > 0.0 && stamp - r.written_at >= options_.timeout;
}

SyncResult Blackboard::synchronize(const FrameChanges& c) {
  if (!std::isfinite(c.stamp) || c.stamp <= 0.0) {
    throw BlackboardError(store_.path() + ": frame stamp must be a finite time > 0, got " + detail::time_text(c.stamp));
  }
  SyncResult result;
  result.frame = store_.begin_write(c.stamp, options_.writer);
  try {
    refresh_if_changed();
    if (const auto last = store_.last_frame(); last && last->stamp && c.stamp < *last->stamp) {
      throw BlackboardError(store_.path() + ": frame stamp " + detail::time_text(c.stamp) +
                            " is before the last frame on the store (" + detail::time_text(*last->stamp) + ")");
    }
    const double t = c.stamp;

    auto write_parts = [&](const std::string& symbol, const ObjectState& s, int rev, Record& r) {
      Fluent pose = make_pose_fluent(pose_name(symbol, rev), s.pose, t);
      Fluent box = make_box_fluent(box_name(symbol, rev), box_pose_name(symbol, rev), s.box_size, t);
      Fluent box_pose = make_pose_fluent(box_pose_name(symbol, rev), s.box_pose, t);
      r.pose_id = store_.insert_fluent(pose, FluentKind::kPose, symbol, rev);
      r.box_id = store_.insert_fluent(box, FluentKind::kBox, symbol, rev);
      r.box_pose_id = store_.insert_fluent(box_pose, FluentKind::kBoxPose, symbol, rev);
      r.pose_instance = pose.instance;
      r.box_instance = box.instance;
      r.written_at = t;
      revisions_[symbol] = rev;
    };
    auto end_parts = [&](const Record& r) {
      for (std::int64_t id : {r.pose_id, r.box_id, r.box_pose_id}) {
        if (id != 0) store_.end_fluent(id, t);
      }
    };
    auto main_fluent = [&](const std::string& symbol, const std::string& category, const Record& r) {
      Fluent m;
      m.class_name = category;
      m.instance = symbol;
      m.start_time = t;
      if (!r.pose_instance.empty()) m.properties.push_back({"hasPose", "Pose", r.pose_instance});
      if (!r.box_instance.empty()) m.properties.push_back({"hasBBox", "BBox", r.box_instance});
      return m;
    };

    for (const auto& symbol : c.destroyed) {
      const auto it = index_.find(symbol);
      if (it == index_.end()) {
        result.rejected.push_back(symbol);
        continue;
      }
      const std::size_t i = it->second;
      store_.end_fluent(records_[i].main_id, t);
      end_parts(records_[i]);
      index_.erase(it);
      if (i + 1 != records_.size()) {
        records_[i] = std::move(records_.back());
        index_[records_[i].written.symbol] = i;
      }
      records_.pop_back();
      ++result.destroyed;
    }

    for (const auto& s : c.discovered) {
      const std::string symbol = s.symbol.empty() ? allocate_symbol(s.category) : s.symbol;
      if (index_.count(symbol)) {
        result.rejected.push_back(symbol);
        result.discovered.push_back(symbol);
        continue;
      }
      const auto rev_it = revisions_.find(symbol);
      const int rev = rev_it == revisions_.end() ? 0 : rev_it->second + 1;
      Record r;
      r.pose_instance = pose_name(symbol, rev);
      r.box_instance = box_name(symbol, rev);
      const Fluent m = main_fluent(symbol, s.category, r);
      r.main_id = store_.insert_fluent(m, FluentKind::kObject, symbol, -1);
      r.main_properties = static_cast<int>(m.properties.size());
      write_parts(symbol, s, rev, r);
      r.written = s;
      r.written.symbol = symbol;
      index_[symbol] = records_.size();
      records_.push_back(std::move(r));
      known_.insert(symbol);
      result.discovered.push_back(symbol);
    }

    for (const auto& s : c.updated) {
      const auto it = index_.find(s.symbol);
      if (it == index_.end()) {
        result.rejected.push_back(s.symbol);
        continue;
      }
      Record& r = records_[it->second];
      if (needs_update(r, s, t)) {
        end_parts(r);
        write_parts(s.symbol, s, revisions_[s.symbol] + 1, r);
        store_.append_property(r.main_id, r.main_properties++, {"hasPose", "Pose", r.pose_instance}, t);
        store_.append_property(r.main_id, r.main_properties++, {"hasBBox", "BBox", r.box_instance}, t);
        const std::string category = r.written.category;
        r.written = s;
        r.written.category = category;
        ++result.updates_written;
      } else {
        ++result.updates_skipped;
      }
      if (s.category != r.written.category) {
        store_.end_fluent(r.main_id, t);
        const Fluent m = main_fluent(s.symbol, s.category, r);
        r.main_id = store_.insert_fluent(m, FluentKind::kObject, s.symbol, -1);
        r.main_properties = static_cast<int>(m.properties.size());
        r.written.category = s.category;
        ++result.categories_changed;
      }
    }
    store_.commit();
  } catch (...) {
    store_.rollback();
    reload_cache();
    throw;
  }
  return result;
}

std::vector<ObjectState> Blackboard::find() {
  std::vector<ObjectState> out;
  const auto mains = store_.open_objects_after(find_cursor_);
  for (const auto& m : mains) {
    find_cursor_ = std::max(find_cursor_, m.id);
    if (known_.count(m.object)) continue;
    auto fluents = plain(store_.fluents_of_object(m.object));
    if (auto s = reconstruct_object(m.object, fluents, detail::kNow)) {
      known_.insert(m.object);
      out.push_back(std::move(*s));
    }
  }
  return out;
}

std::vector<ObjectState> Blackboard::objects_at(double t) const { return objects_from(store_.fluents_valid_at(t), t); }

std::vector<ObjectState> Blackboard::current_objects() const {
  return objects_from(store_.open_fluents(), detail::kNow);
}

std::vector<Fluent> Blackboard::fluents_of(const std::string& symbol) const {
  return plain(store_.fluents_of_object(symbol));
}

std::vector<TrajectoryPoint> Blackboard::history(const std::string& symbol) const {
  const auto fluents = fluents_of(symbol);
  std::vector<double> times;
  for (const auto& f : fluents) {
    times.push_back(f.start_time);
    if (f.finish_time) times.push_back(*f.finish_time);
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  std::vector<TrajectoryPoint> out;
  bool open = false;  // the last point is still valid
  for (double t : times) {
    auto s = reconstruct_object(symbol, fluents, t);
    if (open && (!s || !(*s == out.back().state))) {
      out.back().finish = t;
      open = false;
    }
    if (s && !open) {
      out.push_back({t, std::nullopt, std::move(*s)});
      open = true;
    }
  }
  return out;
}

FluentChanges Blackboard::changes(double from, double to) const {
  FluentChanges out;
  auto in = [&](double t) { return t > from && t <= to; };
  for (auto& sf : store_.fluents_changed(from, to)) {
    const bool started = in(sf.fluent.start_time);
    const bool ended = sf.fluent.finish_time && in(*sf.fluent.finish_time);
    const bool extended = !started && std::any_of(sf.property_added.begin(), sf.property_added.end(), in);
    if (started) out.started.push_back(sf.fluent);
    if (ended) out.ended.push_back(sf.fluent);
    if (extended) out.extended.push_back(sf.fluent);
  }
  return out;
}

std::vector<Fluent> Blackboard::all_fluents() const { return plain(store_.all_fluents()); }

std::optional<double> Blackboard::last_stamp() const {
  const auto last = store_.last_frame();
  return last ? last->stamp : std::nullopt;
}

std::int64_t Blackboard::add_fluents(const std::vector<Fluent>& fluents) {
  // Kinds and owning objects from the references: a fluent with a hasBBox
  // property is an object (the paper's query selects instances that have a
  // bounding box); what it references through hasPose / hasBBox are its pose
  // and box; what a box references through hasPose is the box's pose.
  std::vector<FluentKind> kind(fluents.size(), FluentKind::kOther);
  std::vector<std::string> object(fluents.size());
  std::unordered_multimap<std::string, std::size_t> in_batch;
  for (std::size_t i = 0; i < fluents.size(); ++i) {
    const Fluent& f = fluents[i];
    if (f.instance.empty() || f.class_name.empty()) {
      throw BlackboardError("fluent " + std::to_string(i + 1) + ": empty class or instance");
    }
    if (f.finish_time && *f.finish_time < f.start_time) {
      throw BlackboardError("fluent '" + f.instance + "': finish time before start time");
    }
    in_batch.emplace(f.instance, i);
    if (!f.references("hasBBox").empty()) {
      kind[i] = FluentKind::kObject;
      object[i] = f.instance;
    }
  }
  auto resolve = [&](const Fluent& owner, const std::string& property, FluentKind k, const std::string& obj) {
    for (const auto& ref : owner.references(property)) {
      auto [b, e] = in_batch.equal_range(ref);
      if (b == e) {
        if (store_.fluents_with_instance(ref).empty()) {
          throw BlackboardError("fluent '" + owner.instance + "': " + property + " refers to unknown fluent '" + ref +
                                "'");
        }
        continue;
      }
      for (auto it = b; it != e; ++it) {
        if (kind[it->second] == FluentKind::kOther) {
          kind[it->second] = k;
          object[it->second] = obj;
        }
      }
    }
  };
  for (std::size_t i = 0; i < fluents.size(); ++i) {
    if (kind[i] != FluentKind::kObject) continue;
    resolve(fluents[i], "hasPose", FluentKind::kPose, object[i]);
    resolve(fluents[i], "hasBBox", FluentKind::kBox, object[i]);
  }
  for (std::size_t i = 0; i < fluents.size(); ++i) {
    if (kind[i] == FluentKind::kBox) resolve(fluents[i], "hasPose", FluentKind::kBoxPose, object[i]);
  }
  for (std::size_t i = 0; i < fluents.size(); ++i) {
    if (kind[i] == FluentKind::kOther) {
      if (fluents[i].class_name == "BBox") {
        kind[i] = FluentKind::kBox;
        resolve(fluents[i], "hasPose", FluentKind::kBoxPose, "");
      } else if (fluents[i].class_name == "Pose") {
        kind[i] = FluentKind::kPose;
      }
    }
  }

  const std::int64_t frame = store_.begin_write(std::nullopt, options_.writer);
  try {
    for (std::size_t i = 0; i < fluents.size(); ++i) {
      store_.insert_fluent(fluents[i], kind[i], object[i],
                           detail::parse_revision(fluents[i].instance, object[i], kind[i]));
    }
    store_.commit();
  } catch (...) {
    store_.rollback();
    reload_cache();
    throw;
  }
  reload_cache();
  data_version_ = store_.data_version();
  return frame;
}

}  // namespace anchoring
