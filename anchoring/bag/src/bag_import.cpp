// import_bag: a ROS 1 bag as a recording directory (docs/anchoring/ros-bags.md).
//
// Pass 1 reads every topic but the clouds (transforms, camera info, the
// detection arrays, tables, the recording topic) and builds the frames: one
// per detection array. Pass 2 reads the clouds in time order and writes the
// frames, each with the cloud of its stamp, with the fluent and truth lines
// in place, to a staging directory that replaces the output at the end.
#include "anchoring/bag/bag_import.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "anchoring/bag/transform_buffer.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/recording_writer.hpp"
#include "bag_common.hpp"
#include "pgm/run_monitor.hpp"
#include "ros_bag_io.hpp"

namespace anchoring::bag {

using detail::from_msg;
using detail::where;
using nlohmann::json;

namespace {

constexpr double kMaxTilt = 0.05;  // radians a box's z axis may lean off the map's

// The double a float32 was most likely written from: its shortest decimal
// representation (0.74f comes back as 0.74).
double from_float(float f) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, f);
  double d = f;
  std::from_chars(buf, r.ptr, d);
  return d;
}

struct PendingFrame {
  std::int64_t stamp_ns = 0;
  std::int64_t index = 0;                                      // on the detections topic
  std::vector<std::pair<std::int64_t, ros_io::Marker>> cubes;  // marker index in the array, marker
  std::vector<std::vector<double>> confidences;                // filled once the categories are known
  std::vector<ConfidenceText> texts;
  std::optional<features::Table> table;
  std::optional<json> truth;
  std::int64_t truth_index = -1;
};

struct PendingLine {
  std::int64_t index = 0;  // on the recording topic
  std::int64_t time_ns = 0;
  std::optional<std::int64_t> seq, frames_before;
  RecordingItem item;
};

features::OrientedBox box_from_json(const json& j) {
  features::OrientedBox b;
  const auto& c = j.at("center");
  const auto& s = j.at("size");
  b.center = Eigen::Vector3d(c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>());
  b.size = Eigen::Vector3d(s.at(0).get<double>(), s.at(1).get<double>(), s.at(2).get<double>());
  b.yaw = j.at("yaw").get<double>();
  return b;
}

double wrap_angle(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a <= -M_PI) a += 2 * M_PI;
  return a;
}

class Importer {
 public:
  Importer(const std::filesystem::path& bag, const std::filesystem::path& out, const ImportOptions& options)
      : bag_path_(bag), out_(out), o_(options), reader_(bag.string()) {}

  ImportSummary run();

 private:
  [[noreturn]] void fail(const std::string& topic, std::int64_t index, std::int64_t stamp_ns,
                         const std::string& problem) const {
    throw BagError(bag_path_.string() + ": " + where(topic, index, stamp_ns) + ": " + problem);
  }
  [[noreturn]] void fail(const std::string& problem) const { throw BagError(bag_path_.string() + ": " + problem); }
  double elapsed() const { return watch_.seconds(); }
  void tick() {
    ++done_;
    if (o_.progress && elapsed() - last_progress_ >= 1.0) {
      last_progress_ = elapsed();
      o_.progress(BagProgress{done_, total_, last_progress_});
    }
  }
  std::string topic_list() const;
  void check_topics();
  void pass1();
  void on_tf(const ros_io::MessageView& m, std::int64_t index, bool is_static);
  void on_camera_info(const ros_io::MessageView& m, std::int64_t index);
  void on_detections(const ros_io::MessageView& m, std::int64_t index);
  void on_table(const ros_io::MessageView& m, std::int64_t index);
  void on_recording(const ros_io::MessageView& m, std::int64_t index);
  void settle_header();
  void build_frames();
  RigidTransform map_from(const std::string& frame, std::int64_t stamp_ns, const std::string& topic, std::int64_t index,
                          const char* what) const;
  features::OrganizedCloud to_cloud(const ros_io::PointCloud2& c, std::int64_t index) const;
  void prepare_output();
  void finish_output(const std::filesystem::path& staging);
  void pass2(RecordingWriter& writer);

  std::filesystem::path bag_path_, out_;
  ImportOptions o_;
  ros_io::BagReader reader_;
  pgm::Stopwatch watch_;  // started after the bag is opened
  double last_progress_ = 0.0;
  std::int64_t done_ = 0, total_ = 0;
  std::map<std::string, ros_io::TopicInfo> topics_;

  TransformBuffer tf_;
  std::optional<ros_io::CameraInfo> camera_info_;
  std::int64_t camera_info_index_ = -1;
  std::optional<json> header_json_;
  std::int64_t header_index_ = -1;
  std::vector<PendingFrame> frames_;
  std::vector<std::pair<std::int64_t, ros_io::PolygonStamped>> tables_;  // index, message
  std::vector<PendingLine> lines_;
  std::vector<std::pair<std::int64_t, json>> detection_truth_;  // index, message

  RecordingHeader header_;
  double time_offset_ = 0.0;
  std::string camera_frame_;
  ImportSummary summary_;
  bool existing_recording_ = false;
};

std::string Importer::topic_list() const {
  std::string s;
  for (const auto& [name, t] : topics_) {
    if (!s.empty()) s += ", ";
    s += name + " (" + t.datatype + ", " + std::to_string(t.messages) + ")";
  }
  return s.empty() ? "none" : s;
}

void Importer::check_topics() {
  for (auto& t : reader_.topics()) topics_[t.topic] = t;
  const std::pair<const std::string*, const char*> expected[] = {{&o_.topics.clouds, ros_io::kPointCloud2Type},
                                                                 {&o_.topics.camera_info, ros_io::kCameraInfoType},
                                                                 {&o_.topics.detections, ros_io::kMarkerArrayType},
                                                                 {&o_.topics.table, ros_io::kPolygonType},
                                                                 {&o_.topics.tf, ros_io::kTfType},
                                                                 {&o_.topics.tf_static, ros_io::kTfType},
                                                                 {&o_.topics.recording, ros_io::kStringType}};
  for (const auto& [topic, type] : expected) {
    const auto it = topics_.find(*topic);
    if (it != topics_.end() && it->second.datatype != type) {
      fail("topic " + *topic + " is of type " + it->second.datatype + ", expected " + type);
    }
    if (it != topics_.end()) total_ += it->second.messages;
  }
  const auto det = topics_.find(o_.topics.detections);
  if (det == topics_.end() || det->second.messages == 0) {
    fail("no messages on topic " + o_.topics.detections +
         " (visualization_msgs/MarkerArray, one per frame; "
         "--detections-topic names another); topics in the bag: " +
         topic_list());
  }
  const bool has_tf = topics_.count(o_.topics.tf) || topics_.count(o_.topics.tf_static);
  if (!has_tf) {
    fail("no messages on topic " + o_.topics.tf + " or " + o_.topics.tf_static +
         " (tf2_msgs/TFMessage: the camera pose); topics in the bag: " + topic_list());
  }
}

void Importer::on_tf(const ros_io::MessageView& m, std::int64_t index, bool is_static) {
  ros_io::TfMessage tf;
  if (!m.as(tf)) fail(m.topic(), index, m.time_ns(), "cannot decode tf2_msgs/TFMessage");
  for (std::size_t i = 0; i < tf.transforms.size(); ++i) {
    const auto& t = tf.transforms[i];
    RigidTransform r{from_msg(t.translation), from_msg(t.rotation)};
    const std::string problem = tf_.add(t.header.frame_id, t.child_frame_id, t.header.stamp_ns, r, is_static);
    if (!problem.empty()) {
      fail(m.topic(), index, t.header.stamp_ns, "transform " + std::to_string(i) + ": " + problem);
    }
  }
}

void Importer::on_camera_info(const ros_io::MessageView& m, std::int64_t index) {
  ros_io::CameraInfo info;
  if (!m.as(info)) fail(m.topic(), index, m.time_ns(), "cannot decode sensor_msgs/CameraInfo");
  if (!camera_info_) {
    camera_info_ = info;
    camera_info_index_ = index;
    return;
  }
  const auto& a = *camera_info_;
  if (a.width != info.width || a.height != info.height || a.K != info.K) {
    fail(m.topic(), index, info.header.stamp_ns,
         "camera intrinsics differ from those of message " + std::to_string(camera_info_index_) +
             " (a recording has one camera)");
  }
}

void Importer::on_detections(const ros_io::MessageView& m, std::int64_t index) {
  ros_io::MarkerArray array;
  if (!m.as(array)) fail(m.topic(), index, m.time_ns(), "cannot decode visualization_msgs/MarkerArray");
  PendingFrame f;
  f.index = index;
  std::optional<std::int64_t> stamp;
  for (std::size_t i = 0; i < array.markers.size(); ++i) {
    auto& k = array.markers[i];
    if (!stamp) {
      stamp = k.header.stamp_ns;
    } else if (*stamp != k.header.stamp_ns) {
      fail(m.topic(), index, *stamp,
           "marker " + std::to_string(i) + " has stamp " + format_stamp(k.header.stamp_ns) +
               " s, unlike the array's first marker (one array is one frame)");
    }
    if (k.type != ros_io::Marker::kCube || k.action != ros_io::Marker::kAdd) continue;  // labels, clears
    f.cubes.emplace_back(static_cast<std::int64_t>(i), std::move(k));
  }
  f.stamp_ns = stamp.value_or(m.time_ns());
  if (!frames_.empty() && f.stamp_ns <= frames_.back().stamp_ns) {
    fail(m.topic(), index, f.stamp_ns,
         "stamp does not increase (message " + std::to_string(frames_.back().index) + " has " +
             format_stamp(frames_.back().stamp_ns) + " s); frames must be in time order");
  }
  for (const auto& [i, k] : f.cubes) {
    try {
      f.texts.push_back(parse_confidence_text(k.text));
    } catch (const std::invalid_argument& e) {
      fail(m.topic(), index, f.stamp_ns,
           "marker " + std::to_string(i) + " (ns '" + k.ns + "', id " + std::to_string(k.id) +
               "): confidences in its text: " + e.what());
    }
  }
  frames_.push_back(std::move(f));
}

void Importer::on_table(const ros_io::MessageView& m, std::int64_t index) {
  ros_io::PolygonStamped p;
  if (!m.as(p)) fail(m.topic(), index, m.time_ns(), "cannot decode geometry_msgs/PolygonStamped");
  if (p.points.size() < 3) {
    fail(m.topic(), index, p.header.stamp_ns,
         "a table polygon needs at least 3 points, found " + std::to_string(p.points.size()));
  }
  tables_.emplace_back(index, std::move(p));
}

void Importer::on_recording(const ros_io::MessageView& m, std::int64_t index) {
  ros_io::StringMessage s;
  if (!m.as(s)) fail(m.topic(), index, m.time_ns(), "cannot decode std_msgs/String");
  json j;
  try {
    j = json::parse(s.data);
    const std::string type = j.at("type").get<std::string>();
    if (type == "header") {
      if (header_json_)
        fail(m.topic(), index, m.time_ns(),
             "a second header (message " + std::to_string(header_index_) + " is the first)");
      if (j.value("format", "") != "anchoring-recording" || j.value("version", 0) != kRecordingFormatVersion) {
        fail(m.topic(), index, m.time_ns(), "header of another format or version: " + s.data.substr(0, 200));
      }
      header_json_ = j;
      header_index_ = index;
    } else if (type == "fluent" || type == "truth") {
      PendingLine line;
      line.index = index;
      line.time_ns = m.time_ns();
      if (j.contains("seq")) line.seq = j.at("seq").get<std::int64_t>();
      if (j.contains("frames_before")) line.frames_before = j.at("frames_before").get<std::int64_t>();
      if (type == "fluent") {
        FluentLine f;
        f.stamp = j.at("stamp").get<double>();
        f.name = j.at("name").get<std::string>();
        f.category = j.at("category").get<std::string>();
        f.box = box_from_json(j.at("box"));
        line.item = f;
      } else {
        TruthLine t;
        t.stamp = j.at("stamp").get<double>();
        t.removed = j.at("removed").get<std::vector<std::string>>();
        line.item = t;
      }
      lines_.push_back(std::move(line));
    } else if (type == "detection_truth") {
      j.at("stamp").get<double>();
      if (!j.at("truth").is_array()) throw std::invalid_argument("'truth' is not a list");
      detection_truth_.emplace_back(index, std::move(j));
    } else {
      fail(m.topic(), index, m.time_ns(), "unknown line type '" + type + "'");
    }
  } catch (const BagError&) {
    throw;
  } catch (const std::exception& e) {
    fail(m.topic(), index, m.time_ns(), std::string("bad recording line: ") + e.what());
  }
}

void Importer::pass1() {
  std::map<std::string, std::int64_t> counts;
  const std::vector<std::string> topics{o_.topics.tf,         o_.topics.tf_static, o_.topics.camera_info,
                                        o_.topics.detections, o_.topics.table,     o_.topics.recording};
  reader_.read(topics, [&](const ros_io::MessageView& m) {
    const std::int64_t index = counts[m.topic()]++;
    try {
      // A topic may be named twice (e.g. /tf for both); the first role wins.
      if (m.topic() == o_.topics.tf) {
        on_tf(m, index, false);
      } else if (m.topic() == o_.topics.tf_static) {
        on_tf(m, index, true);
      } else if (m.topic() == o_.topics.camera_info) {
        on_camera_info(m, index);
      } else if (m.topic() == o_.topics.detections) {
        on_detections(m, index);
      } else if (m.topic() == o_.topics.table) {
        on_table(m, index);
      } else if (m.topic() == o_.topics.recording) {
        on_recording(m, index);
      }
    } catch (const BagError&) {
      throw;
    } catch (const std::exception& e) {
      fail(m.topic(), index, m.time_ns(), std::string("cannot read the message: ") + e.what());
    }
    tick();
    return true;
  });
}

void Importer::settle_header() {
  // Scene.
  if (o_.scene) {
    header_.scene = *o_.scene;
  } else if (header_json_ && header_json_->contains("scene")) {
    header_.scene = header_json_->at("scene").get<std::string>();
  } else {
    header_.scene = bag_path_.stem().string();
  }
  if (const std::string problem = scene_name_problem(header_.scene); !problem.empty()) {
    fail("scene name '" + header_.scene + "': " + problem + " (--scene sets another)");
  }
  if (header_json_) time_offset_ = header_json_->value("time_offset", 0.0);
  // Categories.
  if (!o_.categories.empty()) {
    header_.categories = o_.categories;
  } else if (header_json_ && header_json_->contains("categories")) {
    header_.categories = header_json_->at("categories").get<std::vector<std::string>>();
  } else {
    for (const auto& f : frames_) {
      for (std::size_t i = 0; i < f.texts.size(); ++i) {
        if (f.texts[i].list) {
          fail(o_.topics.detections, f.index, f.stamp_ns,
               "marker " + std::to_string(f.cubes[i].first) +
                   ": the confidences are a list, so the category names must be given (--categories)");
        }
        for (const auto& [name, v] : f.texts[i].named) {
          if (std::find(header_.categories.begin(), header_.categories.end(), name) == header_.categories.end()) {
            header_.categories.push_back(name);
          }
        }
      }
    }
    if (header_.categories.empty()) {
      fail("no category names: no detection on " + o_.topics.detections + " names one, there is no header on " +
           o_.topics.recording + ", and --categories is not given");
    }
  }
  {
    std::set<std::string> seen;
    for (const auto& c : header_.categories) {
      if (c.empty() || !seen.insert(c).second) fail("categories: empty or repeated name '" + c + "'");
    }
  }
  // Camera.
  double min_depth = 0.3, max_depth = 4.0;
  std::optional<CameraIntrinsics> from_header;
  if (header_json_ && header_json_->contains("camera")) {
    const auto& c = header_json_->at("camera");
    CameraIntrinsics k;
    k.width = c.at("width").get<int>();
    k.height = c.at("height").get<int>();
    k.fx = c.at("fx").get<double>();
    k.fy = c.at("fy").get<double>();
    k.cx = c.at("cx").get<double>();
    k.cy = c.at("cy").get<double>();
    k.min_depth = c.at("min_depth").get<double>();
    k.max_depth = c.at("max_depth").get<double>();
    min_depth = k.min_depth;
    max_depth = k.max_depth;
    from_header = k;
  }
  if (o_.min_depth) min_depth = *o_.min_depth;
  if (o_.max_depth) max_depth = *o_.max_depth;
  if (camera_info_) {
    const auto& ci = *camera_info_;
    CameraIntrinsics k;
    k.width = static_cast<int>(ci.width);
    k.height = static_cast<int>(ci.height);
    k.fx = ci.K[0];
    k.fy = ci.K[4];
    k.cx = ci.K[2];
    k.cy = ci.K[5];
    k.min_depth = min_depth;
    k.max_depth = max_depth;
    const bool sane = k.width > 0 && k.height > 0 && k.width <= kMaxImageSide && k.height <= kMaxImageSide &&
                      static_cast<long>(k.width) * k.height <= kMaxImagePixels && k.fx > 0 && k.fy > 0 &&
                      std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) && std::isfinite(k.cy);
    if (!sane) {
      fail(o_.topics.camera_info, camera_info_index_, ci.header.stamp_ns,
           "unusable intrinsics (width " + std::to_string(ci.width) + ", height " + std::to_string(ci.height) + ", K " +
               std::to_string(ci.K[0]) + " 0 " + std::to_string(ci.K[2]) + " / 0 " + std::to_string(ci.K[4]) + " " +
               std::to_string(ci.K[5]) + ")");
    }
    header_.camera = k;
  } else if (from_header) {
    from_header->min_depth = min_depth;
    from_header->max_depth = max_depth;
    header_.camera = from_header;
  }
  if (header_.camera && !(header_.camera->min_depth >= 0 && header_.camera->min_depth < header_.camera->max_depth)) {
    fail("depth range " + std::to_string(header_.camera->min_depth) + " to " +
         std::to_string(header_.camera->max_depth) + " m is empty (--min-depth, --max-depth)");
  }
  const auto clouds = topics_.find(o_.topics.clouds);
  const bool has_clouds = clouds != topics_.end() && clouds->second.messages > 0;
  if (has_clouds && !header_.camera) {
    fail("clouds on " + o_.topics.clouds + " but no sensor_msgs/CameraInfo on " + o_.topics.camera_info +
         " (--camera-info-topic names another)");
  }
  // Camera frame.
  camera_frame_ = o_.camera_frame;
  if (camera_frame_.empty() && camera_info_ && !camera_info_->header.frame_id.empty()) {
    camera_frame_ = camera_info_->header.frame_id;
  }
  if (camera_frame_.empty() && has_clouds) {
    reader_.read({o_.topics.clouds}, [&](const ros_io::MessageView& m) {
      ros_io::PointCloud2 c;
      if (m.as(c)) camera_frame_ = c.header.frame_id;
      return false;
    });
  }
  if (camera_frame_.empty()) camera_frame_ = "camera";
}

RigidTransform Importer::map_from(const std::string& frame, std::int64_t stamp_ns, const std::string& topic,
                                  std::int64_t index, const char* what) const {
  if (frame.empty() || frame == o_.map_frame) return RigidTransform{};
  std::string problem;
  const auto t = tf_.lookup(o_.map_frame, frame, stamp_ns, to_nanoseconds(o_.tf_tolerance), &problem);
  if (!t) {
    fail(topic, index, stamp_ns,
         std::string("no transform from '") + frame + "' to '" + o_.map_frame + "' for the " + what + " at " +
             format_stamp(stamp_ns) + " s on " + o_.topics.tf + " / " + o_.topics.tf_static + ": " + problem);
  }
  return *t;
}

void Importer::build_frames() {
  const std::string& topic = o_.topics.detections;
  for (auto& f : frames_) {
    for (std::size_t i = 0; i < f.texts.size(); ++i) {
      try {
        f.confidences.push_back(confidence_vector(f.texts[i], header_.categories));
      } catch (const std::invalid_argument& e) {
        fail(topic, f.index, f.stamp_ns,
             "marker " + std::to_string(f.cubes[i].first) + ": " + e.what() +
                 " (categories: " + json(header_.categories).dump() + ")");
      }
    }
  }
  // Tables: to the frame at their stamp, else to the next frame without one.
  for (auto& [index, p] : tables_) {
    const std::int64_t tol = to_nanoseconds(o_.sync_tolerance);
    auto it = std::lower_bound(frames_.begin(), frames_.end(), p.header.stamp_ns - tol,
                               [](const PendingFrame& f, std::int64_t t) { return f.stamp_ns < t; });
    if (it == frames_.end()) continue;  // after the last frame
    if (std::llabs(it->stamp_ns - p.header.stamp_ns) > tol && it->table) continue;
    const RigidTransform t = map_from(p.header.frame_id, p.header.stamp_ns, o_.topics.table, index, "table");
    std::vector<Eigen::Vector2d> polygon;
    double height = 0;
    for (const auto& q : p.points) {
      Eigen::Vector3d v(from_float(q[0]), from_float(q[1]), from_float(q[2]));
      if (!v.allFinite()) fail(o_.topics.table, index, p.header.stamp_ns, "non-finite polygon point");
      v = t.rotation * v + t.translation;
      polygon.emplace_back(v.x(), v.y());
      height += v.z();
    }
    height /= static_cast<double>(p.points.size());
    // All vertices share one z when given in the map frame: keep it exact.
    if (std::all_of(p.points.begin(), p.points.end(), [&](const auto& q) { return q[2] == p.points[0][2]; }) &&
        (p.header.frame_id.empty() || p.header.frame_id == o_.map_frame)) {
      height = from_float(p.points[0][2]);
    }
    it->table = features::Table::from_polygon(std::move(polygon), height);
    ++summary_.tables;
  }
  // Ground truth of the detections.
  for (auto& [index, j] : detection_truth_) {
    const double stamp = j.at("stamp").get<double>();
    const std::int64_t ns = to_nanoseconds(stamp + time_offset_);
    auto it = std::lower_bound(frames_.begin(), frames_.end(), ns,
                               [](const PendingFrame& f, std::int64_t t) { return f.stamp_ns < t; });
    if (it == frames_.end() || it->stamp_ns != ns) {
      fail(o_.topics.recording, index, ns, "detection truth for a stamp with no message on " + topic);
    }
    if (j.at("truth").size() != it->cubes.size()) {
      fail(o_.topics.recording, index, ns,
           "detection truth lists " + std::to_string(j.at("truth").size()) + " detections, but " + topic + " message " +
               std::to_string(it->index) + " has " + std::to_string(it->cubes.size()) + " boxes");
    }
    it->truth = std::move(j);
    it->truth_index = index;
  }
}

features::OrganizedCloud Importer::to_cloud(const ros_io::PointCloud2& c, std::int64_t index) const {
  const auto& k = *header_.camera;
  const std::string& topic = o_.topics.clouds;
  const std::int64_t stamp = c.header.stamp_ns;
  if (c.height <= 1 && k.height > 1) {
    fail(topic, index, stamp, "the cloud is not organized (height " + std::to_string(c.height) + ")");
  }
  if (static_cast<int>(c.width) != k.width || static_cast<int>(c.height) != k.height) {
    fail(topic, index, stamp,
         "the cloud is " + std::to_string(c.width) + "x" + std::to_string(c.height) + " but the camera is " +
             std::to_string(k.width) + "x" + std::to_string(k.height));
  }
  if (c.is_bigendian) fail(topic, index, stamp, "big-endian clouds are not supported");
  std::uint32_t off[3];
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const auto f = std::find_if(c.fields.begin(), c.fields.end(), [&](const auto& f) { return f.name == names[a]; });
    if (f == c.fields.end()) fail(topic, index, stamp, std::string("the cloud has no field '") + names[a] + "'");
    if (f->datatype != ros_io::PointField::kFloat32) {
      fail(topic, index, stamp, std::string("field '") + names[a] + "' is not FLOAT32");
    }
    if (f->offset + 4 > c.point_step)
      fail(topic, index, stamp, std::string("field '") + names[a] + "' outside the point");
    off[a] = f->offset;
  }
  if (static_cast<std::uint64_t>(c.row_step) < static_cast<std::uint64_t>(c.width) * c.point_step ||
      c.data.size() < static_cast<std::uint64_t>(c.row_step) * c.height) {
    fail(topic, index, stamp,
         "the cloud's data is too short (" + std::to_string(c.data.size()) + " bytes for " + std::to_string(c.height) +
             " rows of " + std::to_string(c.row_step) + ")");
  }
  features::OrganizedCloud out(k.width, k.height);
  const bool packed = c.point_step == 12 && off[0] == 0 && off[1] == 4 && off[2] == 8 && c.row_step == 12 * c.width;
  if (packed) {
    std::memcpy(static_cast<void*>(out.points.data()), c.data.data(), out.points.size() * 12);
  } else {
    for (std::uint32_t v = 0; v < c.height; ++v) {
      for (std::uint32_t u = 0; u < c.width; ++u) {
        const std::uint8_t* p =
            c.data.data() + static_cast<std::size_t>(v) * c.row_step + static_cast<std::size_t>(u) * c.point_step;
        Eigen::Vector3f& q = out.at(static_cast<int>(u), static_cast<int>(v));
        for (int a = 0; a < 3; ++a) std::memcpy(&q[a], p + off[a], 4);
      }
    }
  }
  if (!c.header.frame_id.empty() && c.header.frame_id != camera_frame_) {
    std::string problem;
    const auto t = tf_.lookup(camera_frame_, c.header.frame_id, stamp, to_nanoseconds(o_.tf_tolerance), &problem);
    if (!t) {
      fail(topic, index, stamp,
           "the cloud is in frame '" + c.header.frame_id + "', with no transform to the camera frame '" +
               camera_frame_ + "': " + problem);
    }
    const Eigen::Matrix3f r = t->rotation.toRotationMatrix().cast<float>();
    const Eigen::Vector3f tr = t->translation.cast<float>();
    for (auto& q : out.points) {
      if (features::OrganizedCloud::is_valid(q)) q = r * q + tr;
    }
  }
  return out;
}

void Importer::prepare_output() {
  std::error_code ec;
  if (!std::filesystem::exists(out_, ec)) return;
  if (!std::filesystem::is_directory(out_, ec)) fail("output " + out_.string() + " exists and is not a directory");
  if (std::filesystem::is_empty(out_, ec)) return;
  if (std::filesystem::exists(out_ / "recording.jsonl", ec)) {
    if (!o_.force) fail("output " + out_.string() + " already holds a recording (--force replaces it)");
    existing_recording_ = true;
    return;
  }
  fail("output " + out_.string() + " is not empty and holds no recording");
}

void Importer::finish_output(const std::filesystem::path& staging) {
  std::error_code ec;
  if (existing_recording_) {
    std::filesystem::remove(out_ / "recording.jsonl", ec);
    std::filesystem::remove_all(out_ / "clouds", ec);
    std::filesystem::rename(staging / "recording.jsonl", out_ / "recording.jsonl", ec);
    if (!ec && std::filesystem::exists(staging / "clouds"))
      std::filesystem::rename(staging / "clouds", out_ / "clouds", ec);
    if (ec) fail("cannot move the recording into " + out_.string() + ": " + ec.message());
    std::filesystem::remove_all(staging, ec);
    return;
  }
  if (std::filesystem::exists(out_)) std::filesystem::remove(out_, ec);  // empty
  if (!out_.parent_path().empty()) std::filesystem::create_directories(out_.parent_path(), ec);
  std::filesystem::rename(staging, out_, ec);
  if (ec) fail("cannot move the recording into " + out_.string() + ": " + ec.message());
}

void Importer::pass2(RecordingWriter& writer) {
  // Fluent and truth lines: by their place among the frames when export-bag
  // wrote them, else before the first frame not earlier than their stamp.
  std::vector<std::pair<std::int64_t, const PendingLine*>> placed;  // frames before, line
  for (const auto& line : lines_) {
    std::int64_t before = 0;
    if (line.frames_before) {
      before = std::clamp<std::int64_t>(*line.frames_before, 0, static_cast<std::int64_t>(frames_.size()));
    } else {
      const std::int64_t ns = to_nanoseconds(stamp_of(line.item) + time_offset_);
      before = std::lower_bound(frames_.begin(), frames_.end(), ns,
                                [](const PendingFrame& f, std::int64_t t) { return f.stamp_ns < t; }) -
               frames_.begin();
    }
    placed.emplace_back(before, &line);
  }
  std::stable_sort(placed.begin(), placed.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    if (a.second->seq && b.second->seq) return *a.second->seq < *b.second->seq;
    return stamp_of(a.second->item) < stamp_of(b.second->item);
  });
  std::size_t next_line = 0;
  std::size_t next_frame = 0;
  const auto write_lines_before = [&](std::size_t frame) {
    while (next_line < placed.size() && static_cast<std::size_t>(placed[next_line].first) <= frame) {
      const PendingLine& line = *placed[next_line].second;
      try {
        writer.write(line.item);
      } catch (const RecordingWriteError& e) {
        fail(o_.topics.recording, line.index, line.time_ns, e.what());
      }
      if (std::holds_alternative<FluentLine>(line.item))
        ++summary_.fluents;
      else
        ++summary_.truth_lines;
      ++next_line;
    }
  };
  const auto write_frame = [&](const features::OrganizedCloud* cloud) {
    PendingFrame& f = frames_[next_frame];
    write_lines_before(next_frame);
    Frame frame;
    frame.stamp = to_seconds(f.stamp_ns) - time_offset_;
    const RigidTransform pose = map_from(camera_frame_, f.stamp_ns, o_.topics.detections, f.index, "camera pose");
    frame.camera_pose.position = pose.translation;
    frame.camera_pose.orientation = pose.rotation;
    frame.table = f.table;
    std::set<std::int64_t> track_ids;
    for (std::size_t i = 0; i < f.cubes.size(); ++i) {
      const auto& [marker_index, k] = f.cubes[i];
      const std::string which =
          "marker " + std::to_string(marker_index) + " (ns '" + k.ns + "', id " + std::to_string(k.id) + ")";
      Detection d;
      if (k.ns != o_.untracked_namespace) {
        if (!track_ids.insert(k.id).second) {
          fail(o_.topics.detections, f.index, f.stamp_ns,
               which + ": track id " + std::to_string(k.id) + " appears twice in the frame");
        }
        d.track_id = k.id;
      }
      const RigidTransform t = map_from(k.header.frame_id, f.stamp_ns, o_.topics.detections, f.index, "boxes");
      Eigen::Quaterniond q = from_msg(k.orientation);
      if (q.coeffs().isZero()) q = Eigen::Quaterniond::Identity();  // RViz's unset orientation
      if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 0.01) {
        fail(o_.topics.detections, f.index, f.stamp_ns, which + ": orientation is not a unit quaternion");
      }
      if (std::abs(q.norm() - 1.0) >= 1e-12) q.normalize();
      const bool in_map = k.header.frame_id.empty() || k.header.frame_id == o_.map_frame;
      if (!in_map) q = t.rotation * q;
      const Eigen::Vector3d z_axis = q * Eigen::Vector3d::UnitZ();
      const double tilt = std::acos(std::clamp(z_axis.z(), -1.0, 1.0));
      if (tilt > kMaxTilt) {
        char degrees[32];
        std::snprintf(degrees, sizeof degrees, "%.1f", tilt * 180 / M_PI);
        fail(o_.topics.detections, f.index, f.stamp_ns,
             which + ": the box is tilted by " + degrees + " degrees (a box's z axis is the map's z axis)");
      }
      if (std::abs(q.x()) < 1e-12 && std::abs(q.y()) < 1e-12) {
        d.box.yaw = wrap_angle(2 * std::atan2(q.z(), q.w()));
      } else {
        const Eigen::Vector3d x_axis = q * Eigen::Vector3d::UnitX();
        d.box.yaw = std::atan2(x_axis.y(), x_axis.x());
      }
      const Eigen::Vector3d p = from_msg(k.position);
      d.box.center = in_map ? p : Eigen::Vector3d(t.rotation * p + t.translation);
      d.box.size = from_msg(k.scale);
      if (!d.box.center.allFinite() || !d.box.size.allFinite() || (d.box.size.array() < 0).any()) {
        fail(o_.topics.detections, f.index, f.stamp_ns,
             which + ": non-finite position or negative or non-finite scale");
      }
      d.confidences = f.confidences[i];
      if (f.truth) {
        const json& tj = f.truth->at("truth")[i];
        if (!tj.is_null()) {
          DetectionTruth truth;
          try {
            if (!tj.at("object").is_null()) truth.object = tj.at("object").get<std::string>();
            if (tj.contains("category") && !tj.at("category").is_null()) {
              truth.category = tj.at("category").get<std::string>();
            }
          } catch (const std::exception& e) {
            fail(o_.topics.recording, f.truth_index, f.stamp_ns, std::string("bad detection truth: ") + e.what());
          }
          d.truth = truth;
        }
      }
      frame.detections.push_back(std::move(d));
    }
    try {
      writer.write(frame, cloud);
    } catch (const RecordingWriteError& e) {
      fail(o_.topics.detections, f.index, f.stamp_ns, e.what());
    }
    summary_.detections += static_cast<std::int64_t>(frame.detections.size());
    if (cloud) ++summary_.clouds;
    ++summary_.frames;
    ++next_frame;
  };
  const std::int64_t tol = to_nanoseconds(o_.sync_tolerance);
  std::int64_t cloud_index = 0;
  std::optional<std::int64_t> last_cloud_stamp;
  if (topics_.count(o_.topics.clouds)) {
    reader_.read({o_.topics.clouds}, [&](const ros_io::MessageView& m) {
      const std::int64_t index = cloud_index++;
      tick();
      ros_io::PointCloud2 c;
      try {
        if (!m.as(c)) fail(m.topic(), index, m.time_ns(), "cannot decode sensor_msgs/PointCloud2");
      } catch (const BagError&) {
        throw;
      } catch (const std::exception& e) {
        fail(m.topic(), index, m.time_ns(), std::string("cannot read the message: ") + e.what());
      }
      const std::int64_t s = c.header.stamp_ns;
      if (last_cloud_stamp && s <= *last_cloud_stamp) {
        fail(m.topic(), index, s, "stamp does not increase (clouds must be in time order)");
      }
      last_cloud_stamp = s;
      while (next_frame < frames_.size() && frames_[next_frame].stamp_ns < s - tol) write_frame(nullptr);
      if (next_frame < frames_.size() && std::llabs(frames_[next_frame].stamp_ns - s) <= tol) {
        // The nearest of the frames within the tolerance gets the cloud.
        if (next_frame + 1 < frames_.size() &&
            std::llabs(frames_[next_frame + 1].stamp_ns - s) < std::llabs(frames_[next_frame].stamp_ns - s)) {
          write_frame(nullptr);
        }
        const features::OrganizedCloud cloud = to_cloud(c, index);
        write_frame(&cloud);
      } else {
        ++summary_.clouds_without_frame;
      }
      return true;
    });
  }
  while (next_frame < frames_.size()) write_frame(nullptr);
  write_lines_before(frames_.size());
}

ImportSummary Importer::run() {
  check_topics();
  prepare_output();
  pass1();
  settle_header();
  build_frames();
  const std::filesystem::path staging =
      (out_.has_filename() ? out_ : out_.parent_path()).string() + ".partial-" + std::to_string(::getpid());
  struct Cleanup {
    std::filesystem::path path;
    bool keep = false;
    ~Cleanup() {
      std::error_code ec;
      if (!keep) std::filesystem::remove_all(path, ec);
    }
  } cleanup{staging};
  {
    std::error_code ec;
    std::filesystem::remove_all(staging, ec);
  }
  {
    RecordingWriter writer(staging, header_);
    pass2(writer);
    writer.close();
  }
  // Whatever the bag held, the result must read back as a valid recording.
  try {
    RecordingReader check(staging);
    while (check.next()) {}
  } catch (const RecordingError& e) {
    fail(std::string("the imported recording is not valid: ") + e.what());
  }
  finish_output(staging);
  cleanup.keep = true;
  if (o_.progress) o_.progress(BagProgress{done_, total_, elapsed()});
  summary_.scene = header_.scene;
  summary_.categories = header_.categories;
  summary_.camera_frame = camera_frame_;
  return summary_;
}

}  // namespace

ImportSummary import_bag(const std::filesystem::path& bag, const std::filesystem::path& out_dir,
                         const ImportOptions& options) {
  if (!built_with_rosbag()) throw BagError(without_rosbag_message());
  if (!(options.sync_tolerance >= 0) || !(options.tf_tolerance >= 0)) {
    throw BagError("--sync-tolerance and --tf-tolerance must be >= 0");
  }
  Importer importer(bag, out_dir, options);
  return importer.run();
}

}  // namespace anchoring::bag
