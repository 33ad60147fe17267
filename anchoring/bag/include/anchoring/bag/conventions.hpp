#pragma once
// The conventions shared by `anchoring import-bag`, `anchoring export-bag`
// and `anchoring run --bag` (docs/anchoring/ros-bags.md): topic and frame
// defaults, the confidence vector in a detection marker's text, and whether
// the ROS bag support was built.

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anchoring::bag {

/// Any problem with a bag or with a recording going into one. Messages about
/// a message name its topic, its index on that topic (0-based) and its stamp.
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// False when the project was configured with -DCA_WITH_ROSBAG=OFF (or the
/// ROS packages were missing); the bag functions then throw BagError.
bool built_with_rosbag();
/// "built without ROS bag support (...)": the message of that BagError.
std::string without_rosbag_message();

/// Topic names of a recording in a bag (defaults as documented).
struct BagTopics {
  std::string clouds = "/camera/depth/points";            // sensor_msgs/PointCloud2, organized
  std::string camera_info = "/camera/depth/camera_info";  // sensor_msgs/CameraInfo
  std::string detections = "/anchoring/detections";       // visualization_msgs/MarkerArray, one per frame
  std::string table = "/anchoring/table";                 // geometry_msgs/PolygonStamped
  std::string tf = "/tf";                                 // tf2_msgs/TFMessage
  std::string tf_static = "/tf_static";                   // tf2_msgs/TFMessage
  /// std_msgs/String, one JSON object each: the recording's header, fluent
  /// and truth lines and the ground truth of the detections (none of which
  /// has a ROS message type). Optional on import.
  std::string recording = "/anchoring/recording";
};

/// Namespaces of the detection markers written by export-bag: tracked
/// detections carry their track id as the marker id; those without a track id
/// are in the untracked namespace, numbered by their index in the frame.
inline constexpr const char* kTrackedNamespace = "detections";
inline constexpr const char* kUntrackedNamespace = "untracked";

/// The confidence text of a detection marker as export-bag writes it: a JSON
/// object keyed by category name, in header order, e.g.
/// {"sugar_pot":0.02,"mug":0.8,...} (numbers with round-trip precision).
std::string format_confidences(const std::vector<std::string>& categories, const std::vector<double>& confidences);

/// A confidence text as read: either values by category name (in the order
/// given) or a plain list in category order.
struct ConfidenceText {
  std::vector<std::pair<std::string, double>> named;
  std::optional<std::vector<double>> list;
};

/// Parses the accepted variants (docs/anchoring/ros-bags.md):
///   {"mug": 0.8, "fork": 0.1}           JSON object keyed by category
///   {"confidences": {...} or [...]}     the same under "confidences", "scores" or "probabilities"
///   [0.02, 0.05, ...]                   JSON list in category order
///   [["mug", 0.8], ...] or [{"label": "mug", "score": 0.8}, ...]
///                                       pairs (keys label/category/class/name and score/confidence/probability/p)
///   mug: 0.8, fork: 0.1                 name: value pairs (':' or '='; separated by ',', ';', new lines or spaces)
///   mug                                 one category name alone (confidence 1)
/// Throws std::invalid_argument naming the problem (negative or non-finite
/// values, a name given twice, text that is none of these).
ConfidenceText parse_confidence_text(std::string_view text);

/// The confidence vector in `categories` order: named categories missing
/// from the text are 0. Throws std::invalid_argument on an unknown category
/// name or a list of the wrong length.
std::vector<double> confidence_vector(const ConfidenceText& text, const std::vector<std::string>& categories);

/// Seconds as bag nanoseconds (rounded) and back.
long long to_nanoseconds(double seconds);
double to_seconds(long long nanoseconds);
/// A stamp as printed in messages: seconds with 9 decimals.
std::string format_stamp(long long nanoseconds);

}  // namespace anchoring::bag
