#include "anchoring/bag/marker_observer.hpp"

#include <cstdio>
#include <set>
#include <unistd.h>

#include "anchoring/scene_graph.hpp"
#include "bag_common.hpp"
#include "ros_bag_io.hpp"

namespace anchoring::bag {

using detail::to_msg;

struct MarkerBagObserver::Impl {
  std::filesystem::path path, partial;
  std::vector<std::string> categories;
  CameraIntrinsics camera;
  MarkerBagOptions options;
  std::unique_ptr<ros_io::BagWriter> writer;
  std::set<AnchorId> previous;  // anchors drawn in the last frame
  std::int64_t messages = 0;
  bool closed = false;
};

MarkerBagObserver::MarkerBagObserver(const std::filesystem::path& bag, std::vector<std::string> categories,
                                     std::optional<CameraIntrinsics> camera, MarkerBagOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (!built_with_rosbag()) throw BagError(without_rosbag_message());
  if (!std::isfinite(options.context_range) || options.context_range < 0) {
    throw BagError("the context range must be finite and >= 0");
  }
  impl_->path = bag;
  impl_->partial = bag.string() + ".partial-" + std::to_string(::getpid());
  impl_->categories = std::move(categories);
  impl_->camera = camera.value_or(CameraIntrinsics{});
  impl_->options = std::move(options);
  impl_->writer = std::make_unique<ros_io::BagWriter>(impl_->partial.string(), ros_io::Compression::kNone);
}

MarkerBagObserver::~MarkerBagObserver() {
  if (impl_ && !impl_->closed) {
    impl_->writer.reset();
    std::error_code ec;
    std::filesystem::remove(impl_->partial, ec);
  }
}

std::int64_t MarkerBagObserver::messages() const { return impl_->messages; }

void MarkerBagObserver::close() {
  if (impl_->closed) return;
  impl_->writer->close();
  impl_->writer.reset();
  std::error_code ec;
  std::filesystem::rename(impl_->partial, impl_->path, ec);
  if (ec) throw BagError(impl_->path.string() + ": cannot rename the finished bag into place: " + ec.message());
  impl_->closed = true;
}

void MarkerBagObserver::on_frame(std::int64_t, const Frame& frame, const FrameResult&, const AnchoringSystem& system) {
  Impl& m = *impl_;
  const MarkerBagOptions& o = m.options;
  const double t = frame.stamp + o.time_offset;
  if (t < 0) throw BagError("stamp " + std::to_string(frame.stamp) + " is negative in ROS time (use a time offset)");
  const std::int64_t ns = to_nanoseconds(t);
  const ros_io::Header map_header{0, ns, o.map_frame};
  const WorldModel& world = system.world();

  ros_io::MarkerArray array;
  const auto add = [&](ros_io::Marker k) {
    k.header = map_header;
    array.markers.push_back(std::move(k));
  };
  std::set<AnchorId> current;
  std::vector<Eigen::Vector3d> positions;
  std::vector<bool> tracked;
  for (const Anchor& a : world.anchors()) {
    current.insert(a.id);
    positions.push_back(a.position);
    tracked.push_back(a.tracked());
    ros_io::Marker box;
    box.ns = "anchors";
    box.id = static_cast<std::int32_t>(a.id);
    box.type = ros_io::Marker::kCube;
    box.position = to_msg(a.box.center);
    box.orientation = to_msg(detail::yaw_rotation(a.box.yaw));
    box.scale = to_msg(a.box.size.cwiseMax(Eigen::Vector3d::Constant(0.005)));
    box.color = a.tracked() ? ros_io::Color{0.2f, 0.8f, 0.2f, 0.7f} : ros_io::Color{0.6f, 0.6f, 0.6f, 0.5f};
    add(box);
    ros_io::Marker label;
    label.ns = "labels";
    label.id = static_cast<std::int32_t>(a.id);
    label.type = ros_io::Marker::kTextViewFacing;
    label.position = to_msg(Eigen::Vector3d(a.box.center + Eigen::Vector3d(0, 0, a.box.size.z() / 2 + 0.04)));
    label.scale = ros_io::Vector3{0, 0, 0.04};  // text height
    label.color = a.tracked() ? ros_io::Color{1, 1, 1, 1} : ros_io::Color{0.8f, 0.8f, 0.8f, 1};
    std::string cls = "?";
    if (a.category >= 0 && a.category < static_cast<int>(m.categories.size())) {
      cls = m.categories[static_cast<std::size_t>(a.category)];
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.2f", a.category_probability);
    label.text = a.symbol + ": " + cls + (a.category >= 0 ? buf : "") + (a.tracked() ? "" : " (untracked)");
    add(label);
  }
  for (AnchorId id : m.previous) {
    if (current.count(id)) continue;
    for (const char* ns : {"anchors", "labels"}) {
      ros_io::Marker del;
      del.ns = ns;
      del.id = static_cast<std::int32_t>(id);
      del.action = ros_io::Marker::kDelete;
      add(del);
    }
  }
  m.previous = std::move(current);
  {
    SceneGraphOptions sg;
    sg.context_range = o.context_range;
    const SceneGraph graph = build_scene_graph(positions, tracked, sg);
    ros_io::Marker edges;
    edges.ns = "context";
    edges.id = 0;
    edges.type = ros_io::Marker::kLineList;
    edges.scale = ros_io::Vector3{0.008, 0, 0};
    edges.color = ros_io::Color{0.84f, 0.15f, 0.16f, 0.9f};
    for (const auto& [u, v] : graph.edges) {
      edges.points.push_back(
          to_msg(positions[static_cast<std::size_t>(graph.anchor_of_node[static_cast<std::size_t>(u)])]));
      edges.points.push_back(
          to_msg(positions[static_cast<std::size_t>(graph.anchor_of_node[static_cast<std::size_t>(v)])]));
    }
    add(edges);  // an empty LINE_LIST clears the last frame's edges
  }
  {
    const CameraIntrinsics& k = m.camera;
    const double depth = std::isnan(o.frustum_depth) ? k.max_depth : o.frustum_depth;
    const auto corner = [&](double u, double v) {
      return frame.camera_pose.to_map(Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0) * depth);
    };
    const Eigen::Vector3d apex = frame.camera_pose.position;
    const Eigen::Vector3d c[4] = {corner(0, 0), corner(k.width, 0), corner(k.width, k.height), corner(0, k.height)};
    ros_io::Marker frustum;
    frustum.ns = "camera";
    frustum.id = 0;
    frustum.type = ros_io::Marker::kLineList;
    frustum.scale = ros_io::Vector3{0.01, 0, 0};
    frustum.color = ros_io::Color{0.1f, 0.5f, 1.0f, 0.8f};
    for (int i = 0; i < 4; ++i) {
      frustum.points.push_back(to_msg(apex));
      frustum.points.push_back(to_msg(c[i]));
      frustum.points.push_back(to_msg(c[i]));
      frustum.points.push_back(to_msg(c[(i + 1) % 4]));
    }
    add(frustum);
  }
  if (frame.table) {
    ros_io::Marker table;
    table.ns = "table";
    table.id = 0;
    table.type = ros_io::Marker::kLineStrip;
    table.scale = ros_io::Vector3{0.01, 0, 0};
    table.color = ros_io::Color{0.9f, 0.8f, 0.5f, 1.0f};
    for (const auto& v : frame.table->polygon)
      table.points.push_back(ros_io::Vector3{v.x(), v.y(), frame.table->height});
    if (!frame.table->polygon.empty()) table.points.push_back(table.points.front());
    add(table);
  }
  m.writer->write(o.markers_topic, ns, array);
  ros_io::TfMessage tf;
  ros_io::TransformStamped s;
  s.header = map_header;
  s.child_frame_id = o.camera_frame;
  s.translation = to_msg(frame.camera_pose.position);
  s.rotation = to_msg(frame.camera_pose.orientation);
  tf.transforms.push_back(s);
  m.writer->write(o.tf_topic, ns, tf);
  m.messages += 2;
}

}  // namespace anchoring::bag
