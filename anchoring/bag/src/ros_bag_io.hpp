#pragma once
// A thin layer between the ROS 1 bag library and the rest of the bag part.
// The ROS message headers of Debian do not compile as C++20 (they use
// std::allocator<void>::rebind), so only ros_bag_io.cpp includes them, built
// as C++17; everything else sees these plain structs. Stamps are integer
// nanoseconds since the epoch of the bag's clock.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "anchoring/bag/conventions.hpp"

namespace anchoring::bag::ros_io {

/// Anything the bag library refused (the message names the file).
using BagIoError = anchoring::bag::BagError;

struct Header {
  std::uint32_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::string frame_id;
};

struct Vector3 {
  double x = 0, y = 0, z = 0;
};
struct Quaternion {
  double x = 0, y = 0, z = 0, w = 1;
};
struct Color {
  float r = 0, g = 0, b = 0, a = 1;
};

struct TransformStamped {
  Header header;  // frame_id: the parent frame
  std::string child_frame_id;
  Vector3 translation;
  Quaternion rotation;
};
struct TfMessage {
  std::vector<TransformStamped> transforms;
};

/// visualization_msgs/Marker (types and actions as in the message).
struct Marker {
  enum Type : std::int32_t {
    kArrow = 0,
    kCube = 1,
    kSphere = 2,
    kCylinder = 3,
    kLineStrip = 4,
    kLineList = 5,
    kCubeList = 6,
    kSphereList = 7,
    kPoints = 8,
    kTextViewFacing = 9,
    kMeshResource = 10,
    kTriangleList = 11
  };
  enum Action : std::int32_t { kAdd = 0, kDelete = 2, kDeleteAll = 3 };
  Header header;
  std::string ns;
  std::int32_t id = 0;
  std::int32_t type = kCube;
  std::int32_t action = kAdd;
  Vector3 position;
  Quaternion orientation;
  Vector3 scale;
  Color color;
  std::int64_t lifetime_ns = 0;
  bool frame_locked = false;
  std::vector<Vector3> points;
  std::vector<Color> colors;
  std::string text;
};
struct MarkerArray {
  std::vector<Marker> markers;
};

/// geometry_msgs/PolygonStamped (the message's points are float32).
struct PolygonStamped {
  Header header;
  std::vector<std::array<float, 3>> points;
};

struct CameraInfo {
  Header header;
  std::uint32_t width = 0, height = 0;
  std::string distortion_model;
  std::vector<double> D;
  std::array<double, 9> K{};
  std::array<double, 9> R{};
  std::array<double, 12> P{};
};

struct PointField {
  enum Type : std::uint8_t {
    kInt8 = 1,
    kUint8 = 2,
    kInt16 = 3,
    kUint16 = 4,
    kInt32 = 5,
    kUint32 = 6,
    kFloat32 = 7,
    kFloat64 = 8
  };
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = kFloat32;
  std::uint32_t count = 1;
};
struct PointCloud2 {
  Header header;
  std::uint32_t height = 0, width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = false;
};

struct StringMessage {
  std::string data;
};

/// The ROS type names of the structs above.
inline constexpr const char* kTfType = "tf2_msgs/TFMessage";
inline constexpr const char* kMarkerArrayType = "visualization_msgs/MarkerArray";
inline constexpr const char* kPolygonType = "geometry_msgs/PolygonStamped";
inline constexpr const char* kCameraInfoType = "sensor_msgs/CameraInfo";
inline constexpr const char* kPointCloud2Type = "sensor_msgs/PointCloud2";
inline constexpr const char* kStringType = "std_msgs/String";

enum class Compression { kNone, kBz2, kLz4 };

/// Writes a bag; every write names its topic and record time. Throws
/// BagIoError (naming the file) when the file cannot be written.
class BagWriter {
 public:
  BagWriter(const std::string& path, Compression compression);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;
  void write(const std::string& topic, std::int64_t time_ns, const TfMessage& m);
  void write(const std::string& topic, std::int64_t time_ns, const MarkerArray& m);
  void write(const std::string& topic, std::int64_t time_ns, const PolygonStamped& m);
  void write(const std::string& topic, std::int64_t time_ns, const CameraInfo& m);
  void write(const std::string& topic, std::int64_t time_ns, const PointCloud2& m);
  void write(const std::string& topic, std::int64_t time_ns, const StringMessage& m);
  void close();
  /// The earliest record time a bag accepts (ros::TIME_MIN).
  static std::int64_t min_time_ns();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

struct TopicInfo {
  std::string topic;
  std::string datatype;
  std::int64_t messages = 0;
};

/// One message of a bag during BagReader::read. The as() calls decode it;
/// they return false when the message is of another type.
class MessageView {
 public:
  virtual ~MessageView() = default;
  virtual const std::string& topic() const = 0;
  virtual const std::string& datatype() const = 0;
  virtual std::int64_t time_ns() const = 0;
  virtual bool as(TfMessage& out) const = 0;
  virtual bool as(MarkerArray& out) const = 0;
  virtual bool as(PolygonStamped& out) const = 0;
  virtual bool as(CameraInfo& out) const = 0;
  virtual bool as(PointCloud2& out) const = 0;
  virtual bool as(StringMessage& out) const = 0;
};

class BagReader {
 public:
  /// Opens the bag; throws BagIoError naming the file when it is missing or not a bag.
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;
  /// Every topic with its type and message count, sorted by topic.
  std::vector<TopicInfo> topics() const;
  /// Calls `visit` on every message of `topics`, in record-time order, until
  /// it returns false.
  void read(const std::vector<std::string>& topics, const std::function<bool(const MessageView&)>& visit) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

}  // namespace anchoring::bag::ros_io
