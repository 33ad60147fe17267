#pragma once
// Object fluents of the blackboard (paper Sections 3 and 4.4, Listings 1 and 2).
//
// A fluent is a temporally valid ground fact: a class and an instance name, a
// start time and a finish time, and a list of properties. Fluents are never
// deleted, only ended (their finish time set). An object on the blackboard is
// a set of fluents:
//
//   [Coffee, mug1]          main object fluent: hasPose -> Pose, hasBBox -> BBox
//   [Pose, poseMug1_0]      the object's 6-DoF pose (hasX .. hasYaw)
//   [BBox, bBoxMug1_0]      box dimensions and hasPose -> its centroid pose
//   [Pose, poseBBMug1_0]    the bounding box's centroid pose
//
// When the object moves, the open Pose / BBox / BBox-pose fluents are ended
// and new ones (revision _1, _2, ...) are started and appended to the main
// fluent's properties (Listing 2), so the full trajectory stays available.

#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "features/oriented_box.hpp"

namespace anchoring {

/// Base of every error of the blackboard: the message names the file (store
/// or listing), the line or field and the problem.
class BlackboardError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One property of a fluent, e.g. `[hasX, xsd:float, 5.59]` or
/// `[hasPose, Pose, poseMug1_0]`. Numeric XSD types (see is_numeric_type)
/// carry a double, everything else (references to other fluents, strings)
/// a string.
struct FluentProperty {
  std::string name;                         // e.g. "hasX", "hasPose"
  std::string type;                         // e.g. "xsd:float", "Pose", "BBox"
  std::variant<double, std::string> value;  // number or instance name / text

  bool is_number() const { return std::holds_alternative<double>(value); }
  double number() const { return std::get<double>(value); }
  const std::string& text() const { return std::get<std::string>(value); }
  bool operator==(const FluentProperty&) const = default;
};

/// True for the XSD types whose value is a number (xsd:float, xsd:double,
/// xsd:decimal, xsd:int, xsd:integer, xsd:long).
bool is_numeric_type(const std::string& type);

/// A fluent with its validity interval [start_time, finish_time). An open
/// fluent (still valid) has no finish time; in a listing this is the special
/// value 0 of the paper.
struct Fluent {
  std::string class_name;             // e.g. "Coffee", "Pose", "BBox"
  std::string instance;               // e.g. "mug1", "poseMug1_0"
  double start_time = 0.0;            // seconds (recording / robot clock)
  std::optional<double> finish_time;  // seconds; empty = open
  std::vector<FluentProperty> properties;

  bool is_open() const { return !finish_time.has_value(); }
  /// True when the fluent is valid at time t: start <= t < finish.
  bool valid_at(double t) const { return start_time <= t && (!finish_time || t < *finish_time); }
  /// The first numeric property `name`, or `fallback` when absent (the paper:
  /// properties not specified, like hasRoll, default to 0).
  double number_or(const std::string& name, double fallback = 0.0) const;
  /// The values of all properties called `name` with a string value, in order.
  std::vector<std::string> references(const std::string& name) const;
  bool operator==(const Fluent&) const = default;
};

/// A 6-DoF pose in the map frame: position (metres) and roll, pitch, yaw
/// (radians), as the hasX .. hasYaw properties of a Pose fluent.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
  bool operator==(const Pose& o) const {
    return position == o.position && roll == o.roll && pitch == o.pitch && yaw == o.yaw;
  }
};

/// What the blackboard knows about one object at one time: the input of a
/// blackboard synchronisation and the result of its queries.
struct ObjectState {
  std::string symbol;    // instance name on the blackboard, e.g. "mug1"
  std::string category;  // class of the main fluent, e.g. "Coffee" (the MAP category)
  Pose pose;             // object pose (CAD model frame; equals box_pose without CAD model)
  Pose box_pose;         // pose of the bounding box centroid
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // [x, y, z] side lengths, metres

  /// An object seen as an upright box without a CAD model: the object pose
  /// and the box pose are both the box centre with the box yaw.
  static ObjectState from_box(std::string symbol, std::string category, const features::OrientedBox& box);
  /// The bounding box as a features::OrientedBox (roll and pitch dropped).
  features::OrientedBox box() const;
  bool operator==(const ObjectState&) const = default;
};

/// Kinds of fluents the blackboard interprets; everything else is kept,
/// queried and exported but not interpreted (e.g. "On" relations).
enum class FluentKind { kObject = 0, kPose = 1, kBox = 2, kBoxPose = 3, kOther = 4 };

/// The fluent names of Listing 1 for an object symbol and a revision:
/// pose_name("mug1", 0) = "poseMug1_0", box_name = "bBoxMug1_0",
/// box_pose_name = "poseBBMug1_0".
std::string pose_name(const std::string& symbol, int revision);
std::string box_name(const std::string& symbol, int revision);
std::string box_pose_name(const std::string& symbol, int revision);

/// The Pose fluent of a pose: hasX, hasY, hasZ, then hasRoll and hasPitch
/// only when non-zero (as in Listings 1 and 2), then hasYaw. Open, starting at t.
Fluent make_pose_fluent(const std::string& instance, const Pose& pose, double t);
/// The BBox fluent: hasPose -> box_pose_instance, hasXSize, hasYSize, hasZSize.
Fluent make_box_fluent(const std::string& instance, const std::string& box_pose_instance, const Eigen::Vector3d& size,
                       double t);
/// Reads hasX .. hasYaw of a Pose fluent (absent properties are 0).
Pose pose_of(const Fluent& pose_fluent);

}  // namespace anchoring
