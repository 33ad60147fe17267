#include "anchoring/recording_reader.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <new>
#include <sstream>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "anchoring/point_cloud_io.hpp"

namespace anchoring {

using nlohmann::json;

double stamp_of(const RecordingItem& item) {
  return std::visit([](const auto& x) { return x.stamp; }, item);
}

RecordingError::RecordingError(std::filesystem::path file, std::int64_t line, const std::string& problem)
    : std::runtime_error(file.string() + ":" + std::to_string(line) + ": " + problem),
      file_(std::move(file)),
      line_(line),
      problem_(problem) {}

namespace {

// A problem in one field; turned into a RecordingError with the line number.
struct FieldError {
  std::string message;
};

[[noreturn]] void field_fail(const std::string& path, const std::string& what) {
  throw FieldError{path.empty() ? what : "field '" + path + "': " + what};
}

std::string join(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}
std::string index(const std::string& parent, std::size_t i) { return parent + "[" + std::to_string(i) + "]"; }

const char* type_name(const json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

const json& require(const json& obj, const std::string& parent, const char* key) {
  auto it = obj.find(key);
  if (it == obj.end()) field_fail(join(parent, key), "missing");
  return *it;
}

double number(const json& j, const std::string& path) {
  if (!j.is_number()) field_fail(path, std::string("expected a number, found ") + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) field_fail(path, "not a finite number");
  return v;
}

std::int64_t integer(const json& j, const std::string& path) {
  if (!j.is_number_integer()) {
    field_fail(path,
               std::string("expected an integer, found ") + (j.is_number() ? "a non-integral number" : type_name(j)));
  }
  if (j.is_number_unsigned() &&
      j.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    field_fail(path, "integer " + j.dump() + " is too large");
  }
  return j.get<std::int64_t>();
}

std::string string(const json& j, const std::string& path) {
  if (!j.is_string()) field_fail(path, std::string("expected a string, found ") + type_name(j));
  return j.get<std::string>();
}

const json& array(const json& j, const std::string& path) {
  if (!j.is_array()) field_fail(path, std::string("expected an array, found ") + type_name(j));
  return j;
}

const json& object(const json& j, const std::string& path) {
  if (!j.is_object()) field_fail(path, std::string("expected an object, found ") + type_name(j));
  return j;
}

template <int N>
Eigen::Matrix<double, N, 1> vector_n(const json& j, const std::string& path) {
  array(j, path);
  if (j.size() != N) {
    field_fail(path, "expected " + std::to_string(N) + " numbers, found " + std::to_string(j.size()));
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = number(j[static_cast<std::size_t>(i)], index(path, i));
  return v;
}

features::OrientedBox parse_box(const json& j, const std::string& path) {
  object(j, path);
  features::OrientedBox box;
  box.center = vector_n<3>(require(j, path, "center"), join(path, "center"));
  const std::string size_path = join(path, "size");
  box.size = vector_n<3>(require(j, path, "size"), size_path);
  for (int i = 0; i < 3; ++i) {
    if (box.size[i] < 0.0) {
      std::ostringstream s;
      s << "negative size " << box.size[i];
      field_fail(index(size_path, static_cast<std::size_t>(i)), s.str());
    }
  }
  box.yaw = number(require(j, path, "yaw"), join(path, "yaw"));
  return box;
}

CameraIntrinsics parse_camera(const json& j) {
  const std::string p = "camera";
  object(j, p);
  CameraIntrinsics k;
  const std::int64_t width = integer(require(j, p, "width"), "camera.width");
  const std::int64_t height = integer(require(j, p, "height"), "camera.height");
  if (width <= 0 || height <= 0) field_fail(p, "width and height must be positive");
  if (width > kMaxImageSide || height > kMaxImageSide || width * height > kMaxImagePixels) {
    field_fail(p, std::to_string(width) + "x" + std::to_string(height) +
                      " is larger than the largest supported image (sides up to " + std::to_string(kMaxImageSide) +
                      ", " + std::to_string(kMaxImagePixels) + " pixels in all)");
  }
  k.width = static_cast<int>(width);
  k.height = static_cast<int>(height);
  k.fx = number(require(j, p, "fx"), "camera.fx");
  k.fy = number(require(j, p, "fy"), "camera.fy");
  k.cx = number(require(j, p, "cx"), "camera.cx");
  k.cy = number(require(j, p, "cy"), "camera.cy");
  k.min_depth = number(require(j, p, "min_depth"), "camera.min_depth");
  k.max_depth = number(require(j, p, "max_depth"), "camera.max_depth");
  if (k.width <= 0 || k.height <= 0) field_fail(p, "width and height must be positive");
  if (k.fx <= 0.0 || k.fy <= 0.0) field_fail(p, "fx and fy must be positive");
  if (!(k.min_depth >= 0.0 && k.min_depth < k.max_depth)) {
    field_fail(p, "expected 0 <= min_depth < max_depth");
  }
  return k;
}

CameraPose parse_pose(const json& j) {
  const std::string p = "camera_pose";
  object(j, p);
  CameraPose pose;
  pose.position = vector_n<3>(require(j, p, "position"), "camera_pose.position");
  const Eigen::Vector4d q = vector_n<4>(require(j, p, "orientation"), "camera_pose.orientation");
  const double n = q.norm();
  if (std::abs(n - 1.0) > 1e-2) {
    std::ostringstream s;
    s << "orientation is not a unit quaternion [x, y, z, w] (norm " << n << ")";
    field_fail("camera_pose.orientation", s.str());
  }
  pose.orientation = Eigen::Quaterniond(q[3] / n, q[0] / n, q[1] / n, q[2] / n);
  return pose;
}

features::Table parse_table(const json& j) {
  const std::string p = "table";
  object(j, p);
  const json& poly = array(require(j, p, "polygon"), "table.polygon");
  if (poly.size() < 3) {
    field_fail("table.polygon", "expected at least 3 vertices, found " + std::to_string(poly.size()));
  }
  std::vector<Eigen::Vector2d> vertices;
  vertices.reserve(poly.size());
  for (std::size_t i = 0; i < poly.size(); ++i) {
    vertices.push_back(vector_n<2>(poly[i], index("table.polygon", i)));
  }
  const double height = number(require(j, p, "height"), "table.height");
  return features::Table::from_polygon(std::move(vertices), height);
}

}  // namespace

std::filesystem::path recording_file(const std::filesystem::path& directory) { return directory / "recording.jsonl"; }

std::string scene_name_problem(const std::string& scene) {
  if (scene == "." || scene == "..") return "the scene name '" + scene + "' is not a name";
  for (const char c : scene) {
    if (c == '/' || c == '\\') return "the scene name holds a path separator ('" + std::string(1, c) + "')";
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "the scene name holds a control character";
  }
  return {};
}

std::string cloud_path_problem(const std::string& cloud) {
  if (cloud.empty()) return "the cloud path is empty";
  if (cloud.find('\0') != std::string::npos) return "the cloud path holds a NUL character";
  const std::filesystem::path p(cloud);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) {
    return "the cloud path '" + cloud + "' is absolute; it must be relative to the recording directory";
  }
  int depth = 0;
  for (const auto& part : p) {
    const std::string s = part.string();
    if (s == "..") {
      if (--depth < 0) return "the cloud path '" + cloud + "' leads out of the recording directory";
    } else if (!s.empty() && s != ".") {
      ++depth;
    }
  }
  return {};
}

RecordingReader::RecordingReader(std::filesystem::path directory, RecordingReaderOptions options)
    : directory_(std::move(directory)), options_(options) {
  file_ = recording_file(directory_);
  std::error_code ec;
  if (!std::filesystem::is_directory(directory_, ec)) {
    throw RecordingError(directory_, 0, "not a recording directory (does not exist or is not a directory)");
  }
  if (std::filesystem::is_directory(file_, ec)) {
    throw RecordingError(file_, 0, "is a directory, expected the recording's JSON-lines file");
  }
  in_.open(file_);
  if (!in_) throw RecordingError(file_, 0, "cannot open the recording (recording.jsonl is missing or unreadable)");

  std::string text;
  while (std::getline(in_, text)) {
    ++line_;
    if (text.find_first_not_of(" \t\r") != std::string::npos) break;
    text.clear();
  }
  if (text.find_first_not_of(" \t\r") == std::string::npos) fail("empty file: expected a header line");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    fail(std::string("bad JSON in the header: ") + e.what());
  }
  try {
    object(j, "");
    const auto type = string(require(j, "", "type"), "type");
    if (type != "header") fail("expected a header line first (\"type\": \"header\"), found type '" + type + "'");
    const auto format = string(require(j, "", "format"), "format");
    if (format != "anchoring-recording") {
      field_fail("format", "expected 'anchoring-recording', found '" + format + "'");
    }
    const auto version = integer(require(j, "", "version"), "version");
    if (version != kRecordingFormatVersion) {
      field_fail("version", "unsupported version " + std::to_string(version) + " (this reader reads version " +
                                std::to_string(kRecordingFormatVersion) + ")");
    }
    header_.scene = string(require(j, "", "scene"), "scene");
    if (const std::string problem = scene_name_problem(header_.scene); !problem.empty()) {
      field_fail("scene", problem);
    }
    const json& cats = array(require(j, "", "categories"), "categories");
    if (cats.empty()) field_fail("categories", "expected at least one category");
    std::unordered_set<std::string> seen;
    for (std::size_t i = 0; i < cats.size(); ++i) {
      auto c = string(cats[i], index("categories", i));
      if (c.empty()) field_fail(index("categories", i), "empty category name");
      if (!seen.insert(c).second) field_fail(index("categories", i), "duplicate category '" + c + "'");
      header_.categories.push_back(std::move(c));
    }
    if (auto it = j.find("camera"); it != j.end() && !it->is_null()) header_.camera = parse_camera(*it);
  } catch (const FieldError& e) {
    fail("header: " + e.message);
  }
}

void RecordingReader::fail(const std::string& problem) const { throw RecordingError(file_, line_, problem); }

std::optional<RecordingItem> RecordingReader::next() {
  std::string text;
  try {
    while (std::getline(in_, text)) {
      ++line_;
      if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
      return parse_line(text);
    }
  } catch (const std::bad_alloc&) {
    fail("out of memory reading the line");
  }
  if (in_.bad()) fail("read error");
  return std::nullopt;
}

RecordingItem RecordingReader::parse_line(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    // JSON has no NaN or Infinity; say so rather than only "syntax error".
    for (const char* token : {"NaN", "Infinity", "nan", "inf"}) {
      if (text.find(token) != std::string::npos) {
        fail(std::string("bad JSON: non-finite number (") + token +
             ") where a number is expected; JSON has no NaN or Infinity");
      }
    }
    fail(std::string("bad JSON: ") + e.what());
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    fail(std::string("bad JSON: not a finite number: ") + e.what());
  }
  try {
    object(j, "");
    const auto type = string(require(j, "", "type"), "type");
    if (type == "header") field_fail("type", "a second header line");
    if (type != "frame" && type != "fluent" && type != "truth") {
      field_fail("type", "unknown line type '" + type + "' (expected frame, fluent or truth)");
    }
    const double stamp = number(require(j, "", "stamp"), "stamp");
    if (last_stamp_ && stamp < *last_stamp_) {
      std::ostringstream s;
      s << "stamp " << stamp << " is earlier than the previous line's " << *last_stamp_
        << " (lines must be in time order)";
      field_fail("stamp", s.str());
    }
    const std::size_t k = header_.categories.size();
    auto check_category = [&](const std::string& c, const std::string& path) {
      for (const auto& h : header_.categories) {
        if (h == c) return;
      }
      field_fail(path, "unknown category '" + c + "' (not in the header's categories)");
    };

    if (type == "frame") {
      if (last_frame_stamp_ && !(stamp > *last_frame_stamp_)) {
        std::ostringstream s;
        s << "stamp " << stamp << " does not increase (previous frame: " << *last_frame_stamp_ << ")";
        field_fail("stamp", s.str());
      }
      Frame f;
      f.stamp = stamp;
      f.camera_pose = parse_pose(require(j, "", "camera_pose"));
      if (auto it = j.find("table"); it != j.end() && !it->is_null()) f.table = parse_table(*it);
      if (auto it = j.find("cloud"); it != j.end() && !it->is_null()) {
        f.cloud = string(*it, "cloud");
        if (const std::string problem = cloud_path_problem(*f.cloud); !problem.empty()) field_fail("cloud", problem);
        if (!header_.camera) field_fail("cloud", "a cloud is referenced but the header has no camera");
        if (options_.check_clouds) {
          const auto path = directory_ / *f.cloud;
          std::error_code ec;
          if (!std::filesystem::is_regular_file(path, ec)) {
            field_fail("cloud", "cloud file '" + path.string() + "' does not exist");
          }
          PcdSize size;
          try {
            size = read_pcd_size(path);
          } catch (const PointCloudError& e) {
            field_fail("cloud", e.what());
          }
          if (size.width != header_.camera->width || size.height != header_.camera->height) {
            field_fail("cloud", "cloud '" + *f.cloud + "' is " + std::to_string(size.width) + "x" +
                                    std::to_string(size.height) + " but the camera is " +
                                    std::to_string(header_.camera->width) + "x" +
                                    std::to_string(header_.camera->height));
          }
        }
      }
      const json& dets = array(require(j, "", "detections"), "detections");
      std::unordered_set<std::int64_t> ids_here;
      f.detections.reserve(dets.size());
      for (std::size_t i = 0; i < dets.size(); ++i) {
        const std::string p = index("detections", i);
        const json& dj = object(dets[i], p);
        Detection d;
        if (auto it = dj.find("track_id"); it != dj.end() && !it->is_null()) {
          const auto id = integer(*it, join(p, "track_id"));
          if (!ids_here.insert(id).second) {
            field_fail(join(p, "track_id"), "track id " + std::to_string(id) + " appears twice in one frame");
          }
          d.track_id = id;
        }
        d.box = parse_box(require(dj, p, "box"), join(p, "box"));
        const std::string cp = join(p, "confidences");
        const json& conf = array(require(dj, p, "confidences"), cp);
        if (conf.size() != k) {
          field_fail(
              cp, "expected " + std::to_string(k) + " values (one per category), found " + std::to_string(conf.size()));
        }
        d.confidences.resize(k);
        for (std::size_t c = 0; c < k; ++c) {
          d.confidences[c] = number(conf[c], index(cp, c));
          if (d.confidences[c] < 0.0) field_fail(index(cp, c), "negative confidence");
        }
        if (auto it = dj.find("truth"); it != dj.end() && !it->is_null()) {
          const std::string tp = join(p, "truth");
          object(*it, tp);
          DetectionTruth t;
          const json& o = require(*it, tp, "object");
          if (!o.is_null()) t.object = string(o, join(tp, "object"));
          if (auto c = it->find("category"); c != it->end() && !c->is_null()) {
            t.category = string(*c, join(tp, "category"));
            check_category(*t.category, join(tp, "category"));
          }
          if (t.object && !t.category) field_fail(join(tp, "category"), "missing (required for a real object)");
          d.truth = std::move(t);
        }
        f.detections.push_back(std::move(d));
      }
      last_frame_stamp_ = stamp;
      last_stamp_ = stamp;
      return f;
    }
    if (type == "fluent") {
      FluentLine fl;
      fl.stamp = stamp;
      fl.name = string(require(j, "", "name"), "name");
      if (fl.name.empty()) field_fail("name", "empty name");
      fl.category = string(require(j, "", "category"), "category");
      check_category(fl.category, "category");
      fl.box = parse_box(require(j, "", "box"), "box");
      last_stamp_ = stamp;
      return fl;
    }
    if (type == "truth") {
      TruthLine t;
      t.stamp = stamp;
      const json& removed = array(require(j, "", "removed"), "removed");
      for (std::size_t i = 0; i < removed.size(); ++i) t.removed.push_back(string(removed[i], index("removed", i)));
      last_stamp_ = stamp;
      return t;
    }
    field_fail("type", "unknown line type '" + type + "'");
  } catch (const FieldError& e) {
    fail(e.message);
  }
}

features::OrganizedCloud RecordingReader::load_cloud(const Frame& frame) const {
  if (!frame.cloud) throw RecordingError(file_, line_, "the frame has no cloud");
  if (!header_.camera) throw RecordingError(file_, line_, "the header has no camera");
  try {
    return read_point_cloud(directory_ / *frame.cloud, *header_.camera);
  } catch (const PointCloudError& e) {
    throw RecordingError(file_, line_, e.what());
  }
}

}  // namespace anchoring
