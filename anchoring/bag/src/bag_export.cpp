// export_bag: a recording directory as a ROS 1 bag (docs/anchoring/ros-bags.md).
#include "anchoring/bag/bag_export.hpp"

#include <cmath>
#include <cstring>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "anchoring/recording_reader.hpp"
#include "bag_common.hpp"
#include "pgm/run_monitor.hpp"
#include "ros_bag_io.hpp"

namespace anchoring::bag {

using detail::to_msg;
using nlohmann::json;

namespace {

json box_json(const features::OrientedBox& b) {
  return json{{"center", {b.center.x(), b.center.y(), b.center.z()}},
              {"size", {b.size.x(), b.size.y(), b.size.z()}},
              {"yaw", b.yaw}};
}

ros_io::PointCloud2 cloud_message(const features::OrganizedCloud& cloud, const ros_io::Header& header) {
  static_assert(sizeof(Eigen::Vector3f) == 12, "points are three packed floats");
  ros_io::PointCloud2 m;
  m.header = header;
  m.width = static_cast<std::uint32_t>(cloud.width);
  m.height = static_cast<std::uint32_t>(cloud.height);
  m.fields = {{"x", 0, ros_io::PointField::kFloat32, 1},
              {"y", 4, ros_io::PointField::kFloat32, 1},
              {"z", 8, ros_io::PointField::kFloat32, 1}};
  m.is_bigendian = false;
  m.point_step = 12;
  m.row_step = 12 * m.width;
  m.data.resize(cloud.points.size() * 12);
  if (!cloud.points.empty()) std::memcpy(m.data.data(), cloud.points.data(), m.data.size());
  m.is_dense = false;
  return m;
}

}  // namespace

ExportSummary export_bag(const std::filesystem::path& recording, const std::filesystem::path& bag_path,
                         const ExportOptions& options) {
  if (!built_with_rosbag()) throw BagError(without_rosbag_message());
  if (!std::isfinite(options.time_offset)) throw BagError("--time-offset must be finite");
  if (options.map_frame.empty() || options.camera_frame.empty()) throw BagError("empty frame name");
  RecordingReader reader(recording);
  const RecordingHeader& header = reader.header();
  {
    std::error_code ec;
    if (std::filesystem::equivalent(bag_path, reader.file(), ec)) {
      throw BagError(bag_path.string() + ": the bag would overwrite its recording");
    }
  }
  const pgm::Stopwatch watch;
  const auto elapsed = [&] { return watch.seconds(); };
  double last_progress = 0.0;

  const std::filesystem::path partial = bag_path.string() + ".partial-" + std::to_string(::getpid());
  struct Cleanup {
    std::filesystem::path path;
    bool keep = false;
    ~Cleanup() {
      std::error_code ec;
      if (!keep) std::filesystem::remove(path, ec);
    }
  } cleanup{partial};

  ros_io::Compression compression = ros_io::Compression::kNone;
  if (options.compression == BagCompression::kBz2) compression = ros_io::Compression::kBz2;
  if (options.compression == BagCompression::kLz4) compression = ros_io::Compression::kLz4;
  ros_io::BagWriter bag(partial.string(), compression);
  ExportSummary summary;
  const BagTopics& topics = options.topics;

  const auto ros_stamp = [&](double stamp) {
    const double t = stamp + options.time_offset;
    if (t < 0) {
      throw BagError(reader.file().string() + ":" + std::to_string(reader.line_number()) + ": stamp " +
                     std::to_string(stamp) + " is negative in ROS time (use --time-offset)");
    }
    return static_cast<std::int64_t>(to_nanoseconds(t));
  };
  std::uint32_t seq = 0;
  std::int64_t annotation_seq = 0;
  std::int64_t frames_before = 0;
  const auto annotate = [&](json j, std::int64_t time_ns) {
    if (!options.recording_topic) return;
    j["seq"] = annotation_seq++;
    bag.write(topics.recording, time_ns, ros_io::StringMessage{j.dump()});
    ++summary.messages;
  };
  {
    json h{{"type", "header"},
           {"format", "anchoring-recording"},
           {"version", kRecordingFormatVersion},
           {"scene", header.scene},
           {"categories", header.categories}};
    if (header.camera) {
      const auto& k = *header.camera;
      h["camera"] = {
          {"width", k.width},         {"height", k.height},      {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
          {"min_depth", k.min_depth}, {"max_depth", k.max_depth}};
    }
    if (options.time_offset != 0.0) h["time_offset"] = options.time_offset;
    annotate(h, ros_io::BagWriter::min_time_ns());
  }
  ros_io::CameraInfo info;
  if (header.camera) {
    const auto& k = *header.camera;
    info.width = static_cast<std::uint32_t>(k.width);
    info.height = static_cast<std::uint32_t>(k.height);
    info.distortion_model = "plumb_bob";
    info.D = {0, 0, 0, 0, 0};
    info.K = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
    info.header.frame_id = options.camera_frame;
  }
  std::int64_t items = 0;
  while (auto item = reader.next()) {
    ++items;
    if (const auto* frame = std::get_if<Frame>(&*item)) {
      const std::int64_t t = ros_stamp(frame->stamp);
      ros_io::Header map_header{seq, t, options.map_frame};
      ros_io::Header camera_header{seq, t, options.camera_frame};
      ++seq;
      {
        ros_io::TfMessage tf;
        ros_io::TransformStamped s;
        s.header = map_header;
        s.child_frame_id = options.camera_frame;
        s.translation = to_msg(frame->camera_pose.position);
        s.rotation = to_msg(frame->camera_pose.orientation);
        tf.transforms.push_back(s);
        bag.write(topics.tf, t, tf);
      }
      if (header.camera) {
        info.header.seq = camera_header.seq;
        info.header.stamp_ns = t;
        bag.write(topics.camera_info, t, info);
        summary.messages += 1;
      }
      if (frame->cloud) {
        const features::OrganizedCloud cloud = reader.load_cloud(*frame);
        bag.write(topics.clouds, t, cloud_message(cloud, camera_header));
        ++summary.clouds;
        ++summary.messages;
      }
      if (frame->table) {
        ros_io::PolygonStamped poly;
        poly.header = map_header;
        for (const auto& v : frame->table->polygon) {
          poly.points.push_back(
              {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(frame->table->height)});
        }
        bag.write(topics.table, t, poly);
        ++summary.messages;
      }
      ros_io::MarkerArray markers;
      {
        ros_io::Marker clear;  // RViz drops the previous frame's boxes
        clear.header = map_header;
        clear.action = ros_io::Marker::kDeleteAll;
        markers.markers.push_back(clear);
      }
      json truth = json::array();
      bool any_truth = false;
      for (std::size_t i = 0; i < frame->detections.size(); ++i) {
        const Detection& d = frame->detections[i];
        ros_io::Marker m;
        m.header = map_header;
        if (d.track_id) {
          if (*d.track_id < INT32_MIN || *d.track_id > INT32_MAX) {
            throw BagError(reader.file().string() + ":" + std::to_string(reader.line_number()) + ": track id " +
                           std::to_string(*d.track_id) + " does not fit a marker id (32 bits)");
          }
          m.ns = kTrackedNamespace;
          m.id = static_cast<std::int32_t>(*d.track_id);
        } else {
          m.ns = kUntrackedNamespace;
          m.id = static_cast<std::int32_t>(i);
        }
        m.type = ros_io::Marker::kCube;
        m.action = ros_io::Marker::kAdd;
        m.position = to_msg(d.box.center);
        m.orientation = to_msg(detail::yaw_rotation(d.box.yaw));
        m.scale = to_msg(d.box.size);
        int top = -1;
        for (std::size_t c = 0; c < d.confidences.size(); ++c) {
          if (top < 0 || d.confidences[c] > d.confidences[static_cast<std::size_t>(top)]) top = static_cast<int>(c);
        }
        m.color = detail::category_color(top, 0.6f);
        m.text = format_confidences(header.categories, d.confidences);
        markers.markers.push_back(std::move(m));
        if (d.truth) {
          any_truth = true;
          json tj{{"object", nullptr}};
          if (d.truth->object) tj["object"] = *d.truth->object;
          if (d.truth->category) tj["category"] = *d.truth->category;
          truth.push_back(std::move(tj));
        } else {
          truth.push_back(nullptr);
        }
      }
      bag.write(topics.detections, t, markers);
      summary.messages += 2;  // tf and detections
      if (any_truth) {
        annotate(json{{"type", "detection_truth"}, {"stamp", frame->stamp}, {"truth", std::move(truth)}}, t);
      }
      ++summary.frames;
      ++frames_before;
    } else if (const auto* fluent = std::get_if<FluentLine>(&*item)) {
      annotate(json{{"type", "fluent"},
                    {"stamp", fluent->stamp},
                    {"name", fluent->name},
                    {"category", fluent->category},
                    {"box", box_json(fluent->box)},
                    {"frames_before", frames_before}},
               ros_stamp(fluent->stamp));
    } else {
      const auto& truth = std::get<TruthLine>(*item);
      annotate(
          json{{"type", "truth"}, {"stamp", truth.stamp}, {"removed", truth.removed}, {"frames_before", frames_before}},
          ros_stamp(truth.stamp));
    }
    if (options.progress && elapsed() - last_progress >= 1.0) {
      last_progress = elapsed();
      options.progress(BagProgress{items, 0, last_progress});
    }
  }
  bag.close();
  std::error_code ec;
  std::filesystem::rename(partial, bag_path, ec);
  if (ec) throw BagError(bag_path.string() + ": cannot rename the finished bag into place: " + ec.message());
  cleanup.keep = true;
  if (options.progress) options.progress(BagProgress{items, items, elapsed()});
  return summary;
}

}  // namespace anchoring::bag
