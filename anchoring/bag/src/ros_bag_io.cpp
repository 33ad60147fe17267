// The only file that includes the ROS headers (built as C++17, see
// ros_bag_io.hpp): conversions between the ROS 1 messages and the plain
// structs, and the rosbag calls.
#include "ros_bag_io.hpp"

#include <algorithm>
#include <map>
#include <optional>
#include <utility>

#include <geometry_msgs/PolygonStamped.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

namespace anchoring::bag::ros_io {
namespace {

ros::Time to_ros_time(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(std::max<std::int64_t>(ns, 0)));
  return t;
}
std::int64_t from_ros_time(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }

std_msgs::Header to_ros(const Header& h) {
  std_msgs::Header r;
  r.seq = h.seq;
  r.stamp = to_ros_time(h.stamp_ns);
  r.frame_id = h.frame_id;
  return r;
}
Header from_ros(const std_msgs::Header& r) {
  Header h;
  h.seq = r.seq;
  h.stamp_ns = from_ros_time(r.stamp);
  h.frame_id = r.frame_id;
  return h;
}

geometry_msgs::Vector3 to_ros_vector(const Vector3& v) {
  geometry_msgs::Vector3 r;
  r.x = v.x;
  r.y = v.y;
  r.z = v.z;
  return r;
}
geometry_msgs::Point to_ros_point(const Vector3& v) {
  geometry_msgs::Point r;
  r.x = v.x;
  r.y = v.y;
  r.z = v.z;
  return r;
}
geometry_msgs::Quaternion to_ros(const Quaternion& q) {
  geometry_msgs::Quaternion r;
  r.x = q.x;
  r.y = q.y;
  r.z = q.z;
  r.w = q.w;
  return r;
}
std_msgs::ColorRGBA to_ros(const Color& c) {
  std_msgs::ColorRGBA r;
  r.r = c.r;
  r.g = c.g;
  r.b = c.b;
  r.a = c.a;
  return r;
}
template <class V>
Vector3 from_ros_vector(const V& v) {
  return Vector3{v.x, v.y, v.z};
}
Quaternion from_ros(const geometry_msgs::Quaternion& q) { return Quaternion{q.x, q.y, q.z, q.w}; }
Color from_ros(const std_msgs::ColorRGBA& c) { return Color{c.r, c.g, c.b, c.a}; }

tf2_msgs::TFMessage to_ros(const TfMessage& m) {
  tf2_msgs::TFMessage r;
  r.transforms.reserve(m.transforms.size());
  for (const auto& t : m.transforms) {
    geometry_msgs::TransformStamped s;
    s.header = to_ros(t.header);
    s.child_frame_id = t.child_frame_id;
    s.transform.translation = to_ros_vector(t.translation);
    s.transform.rotation = to_ros(t.rotation);
    r.transforms.push_back(std::move(s));
  }
  return r;
}
TfMessage from_ros(const tf2_msgs::TFMessage& r) {
  TfMessage m;
  m.transforms.reserve(r.transforms.size());
  for (const auto& s : r.transforms) {
    TransformStamped t;
    t.header = from_ros(s.header);
    t.child_frame_id = s.child_frame_id;
    t.translation = from_ros_vector(s.transform.translation);
    t.rotation = from_ros(s.transform.rotation);
    m.transforms.push_back(std::move(t));
  }
  return m;
}

visualization_msgs::MarkerArray to_ros(const MarkerArray& m) {
  visualization_msgs::MarkerArray r;
  r.markers.reserve(m.markers.size());
  for (const auto& k : m.markers) {
    visualization_msgs::Marker s;
    s.header = to_ros(k.header);
    s.ns = k.ns;
    s.id = k.id;
    s.type = k.type;
    s.action = k.action;
    s.pose.position = to_ros_point(k.position);
    s.pose.orientation = to_ros(k.orientation);
    s.scale = to_ros_vector(k.scale);
    s.color = to_ros(k.color);
    s.lifetime.fromNSec(k.lifetime_ns);
    s.frame_locked = k.frame_locked;
    s.points.reserve(k.points.size());
    for (const auto& p : k.points) s.points.push_back(to_ros_point(p));
    s.colors.reserve(k.colors.size());
    for (const auto& c : k.colors) s.colors.push_back(to_ros(c));
    s.text = k.text;
    r.markers.push_back(std::move(s));
  }
  return r;
}
MarkerArray from_ros(const visualization_msgs::MarkerArray& r) {
  MarkerArray m;
  m.markers.reserve(r.markers.size());
  for (const auto& s : r.markers) {
    Marker k;
    k.header = from_ros(s.header);
    k.ns = s.ns;
    k.id = s.id;
    k.type = s.type;
    k.action = s.action;
    k.position = from_ros_vector(s.pose.position);
    k.orientation = from_ros(s.pose.orientation);
    k.scale = from_ros_vector(s.scale);
    k.color = from_ros(s.color);
    k.lifetime_ns = s.lifetime.toNSec();
    k.frame_locked = s.frame_locked;
    for (const auto& p : s.points) k.points.push_back(from_ros_vector(p));
    for (const auto& c : s.colors) k.colors.push_back(from_ros(c));
    k.text = s.text;
    m.markers.push_back(std::move(k));
  }
  return m;
}

geometry_msgs::PolygonStamped to_ros(const PolygonStamped& m) {
  geometry_msgs::PolygonStamped r;
  r.header = to_ros(m.header);
  for (const auto& p : m.points) {
    geometry_msgs::Point32 q;
    q.x = p[0];
    q.y = p[1];
    q.z = p[2];
    r.polygon.points.push_back(q);
  }
  return r;
}
PolygonStamped from_ros(const geometry_msgs::PolygonStamped& r) {
  PolygonStamped m;
  m.header = from_ros(r.header);
  for (const auto& q : r.polygon.points) m.points.push_back({q.x, q.y, q.z});
  return m;
}

sensor_msgs::CameraInfo to_ros(const CameraInfo& m) {
  sensor_msgs::CameraInfo r;
  r.header = to_ros(m.header);
  r.width = m.width;
  r.height = m.height;
  r.distortion_model = m.distortion_model;
  r.D = m.D;
  std::copy(m.K.begin(), m.K.end(), r.K.begin());
  std::copy(m.R.begin(), m.R.end(), r.R.begin());
  std::copy(m.P.begin(), m.P.end(), r.P.begin());
  return r;
}
CameraInfo from_ros(const sensor_msgs::CameraInfo& r) {
  CameraInfo m;
  m.header = from_ros(r.header);
  m.width = r.width;
  m.height = r.height;
  m.distortion_model = r.distortion_model;
  m.D = r.D;
  std::copy(r.K.begin(), r.K.end(), m.K.begin());
  std::copy(r.R.begin(), r.R.end(), m.R.begin());
  std::copy(r.P.begin(), r.P.end(), m.P.begin());
  return m;
}

sensor_msgs::PointCloud2 to_ros(const PointCloud2& m) {
  sensor_msgs::PointCloud2 r;
  r.header = to_ros(m.header);
  r.height = m.height;
  r.width = m.width;
  for (const auto& f : m.fields) {
    sensor_msgs::PointField g;
    g.name = f.name;
    g.offset = f.offset;
    g.datatype = f.datatype;
    g.count = f.count;
    r.fields.push_back(g);
  }
  r.is_bigendian = m.is_bigendian;
  r.point_step = m.point_step;
  r.row_step = m.row_step;
  r.data = m.data;
  r.is_dense = m.is_dense;
  return r;
}
void from_ros(sensor_msgs::PointCloud2& r, PointCloud2& m) {
  m.header = from_ros(r.header);
  m.height = r.height;
  m.width = r.width;
  m.fields.clear();
  for (const auto& g : r.fields) m.fields.push_back(PointField{g.name, g.offset, g.datatype, g.count});
  m.is_bigendian = r.is_bigendian;
  m.point_step = r.point_step;
  m.row_step = r.row_step;
  m.data.swap(r.data);  // the cloud's bytes are moved, not copied
  m.is_dense = r.is_dense;
}

template <class Ros>
void write_message(rosbag::Bag& bag, const std::string& path, const std::string& topic, std::int64_t time_ns,
                   const Ros& message) {
  try {
    bag.write(topic, to_ros_time(std::max(time_ns, BagWriter::min_time_ns())), message);
  } catch (const std::exception& e) {
    throw BagIoError(path + ": cannot write " + topic + ": " + e.what());
  }
}

}  // namespace

struct BagWriter::Impl {
  rosbag::Bag bag;
};

BagWriter::BagWriter(const std::string& path, Compression compression) : impl_(std::make_unique<Impl>()), path_(path) {
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
    switch (compression) {
      case Compression::kNone: impl_->bag.setCompression(rosbag::compression::Uncompressed); break;
      case Compression::kBz2: impl_->bag.setCompression(rosbag::compression::BZ2); break;
      case Compression::kLz4: impl_->bag.setCompression(rosbag::compression::LZ4); break;
    }
  } catch (const std::exception& e) {
    throw BagIoError(path + ": cannot open for writing: " + e.what());
  }
}
BagWriter::~BagWriter() {
  try {
    if (impl_) impl_->bag.close();
  } catch (...) {}
}
std::int64_t BagWriter::min_time_ns() { return from_ros_time(ros::TIME_MIN); }
void BagWriter::write(const std::string& topic, std::int64_t t, const TfMessage& m) {
  write_message(impl_->bag, path_, topic, t, to_ros(m));
}
void BagWriter::write(const std::string& topic, std::int64_t t, const MarkerArray& m) {
  write_message(impl_->bag, path_, topic, t, to_ros(m));
}
void BagWriter::write(const std::string& topic, std::int64_t t, const PolygonStamped& m) {
  write_message(impl_->bag, path_, topic, t, to_ros(m));
}
void BagWriter::write(const std::string& topic, std::int64_t t, const CameraInfo& m) {
  write_message(impl_->bag, path_, topic, t, to_ros(m));
}
void BagWriter::write(const std::string& topic, std::int64_t t, const PointCloud2& m) {
  write_message(impl_->bag, path_, topic, t, to_ros(m));
}
void BagWriter::write(const std::string& topic, std::int64_t t, const StringMessage& m) {
  std_msgs::String s;
  s.data = m.data;
  write_message(impl_->bag, path_, topic, t, s);
}
void BagWriter::close() {
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw BagIoError(path_ + ": cannot close: " + e.what());
  }
}

struct BagReader::Impl {
  rosbag::Bag bag;
};

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw BagIoError(path + ": cannot read the bag: " + e.what());
  }
}
BagReader::~BagReader() = default;

std::vector<TopicInfo> BagReader::topics() const {
  std::map<std::string, TopicInfo> by_topic;
  try {
    rosbag::View view(impl_->bag);
    for (const rosbag::ConnectionInfo* c : view.getConnections()) {
      auto& t = by_topic[c->topic];
      t.topic = c->topic;
      t.datatype = c->datatype;
    }
    for (auto& [name, t] : by_topic) {
      rosbag::View one(impl_->bag, rosbag::TopicQuery(name));
      t.messages = static_cast<std::int64_t>(one.size());
    }
  } catch (const std::exception& e) {
    throw BagIoError(path_ + ": cannot read the bag's index: " + e.what());
  }
  std::vector<TopicInfo> out;
  for (auto& [name, t] : by_topic) out.push_back(std::move(t));
  return out;
}

namespace {

class RosMessageView : public MessageView {
 public:
  explicit RosMessageView(const rosbag::MessageInstance& m)
      : m_(m), topic_(m.getTopic()), datatype_(m.getDataType()), time_(from_ros_time(m.getTime())) {}
  const std::string& topic() const override { return topic_; }
  const std::string& datatype() const override { return datatype_; }
  std::int64_t time_ns() const override { return time_; }
  bool as(TfMessage& out) const override { return convert<tf2_msgs::TFMessage>(out); }
  bool as(MarkerArray& out) const override { return convert<visualization_msgs::MarkerArray>(out); }
  bool as(PolygonStamped& out) const override { return convert<geometry_msgs::PolygonStamped>(out); }
  bool as(CameraInfo& out) const override { return convert<sensor_msgs::CameraInfo>(out); }
  bool as(PointCloud2& out) const override {
    auto p = m_.instantiate<sensor_msgs::PointCloud2>();
    if (!p) return false;
    from_ros(*p, out);
    return true;
  }
  bool as(StringMessage& out) const override {
    auto p = m_.instantiate<std_msgs::String>();
    if (!p) return false;
    out.data = p->data;
    return true;
  }

 private:
  template <class Ros, class Out>
  bool convert(Out& out) const {
    auto p = m_.instantiate<Ros>();
    if (!p) return false;
    out = from_ros(*p);
    return true;
  }
  const rosbag::MessageInstance& m_;
  std::string topic_, datatype_;
  std::int64_t time_;
};

}  // namespace

void BagReader::read(const std::vector<std::string>& topics,
                     const std::function<bool(const MessageView&)>& visit) const {
  if (topics.empty()) return;
  rosbag::View view;
  try {
    view.addQuery(impl_->bag, rosbag::TopicQuery(topics));
  } catch (const std::exception& e) {
    throw BagIoError(path_ + ": cannot read the bag's index: " + e.what());
  }
  // Errors of the visitor pass through; those of the bag library are named.
  auto it = view.begin();
  while (true) {
    try {
      if (it == view.end()) break;
    } catch (const std::exception& e) {
      throw BagIoError(path_ + ": cannot read the bag: " + e.what());
    }
    std::optional<RosMessageView> current;
    try {
      current.emplace(*it);
    } catch (const std::exception& e) {
      throw BagIoError(path_ + ": cannot read a message: " + e.what());
    }
    if (!visit(*current)) break;
    try {
      ++it;
    } catch (const std::exception& e) {
      throw BagIoError(path_ + ": cannot read the bag: " + e.what());
    }
  }
}

}  // namespace anchoring::bag::ros_io
