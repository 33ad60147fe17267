#include "anchoring/fluent.hpp"

#include <array>
#include <cctype>

namespace anchoring {

bool is_numeric_type(const std::string& type) {
  static constexpr std::array<const char*, 6> kNumeric = {"xsd:float", "xsd:double",  "xsd:decimal",
                                                          "xsd:int",   "xsd:integer", "xsd:long"};
  for (const char* t : kNumeric) {
    if (type == t) return true;
  }
  return false;
}

double Fluent::number_or(const std::string& name, double fallback) const {
  for (const auto& p : properties) {
    if (p.name == name && p.is_number()) return p.number();
  }
  return fallback;
}

std::vector<std::string> Fluent::references(const std::string& name) const {
  std::vector<std::string> out;
  for (const auto& p : properties) {
    if (p.name == name && !p.is_number()) out.push_back(p.text());
  }
  return out;
}

ObjectState ObjectState::from_box(std::string symbol, std::string category, const features::OrientedBox& box) {
  ObjectState s;
  s.symbol = std::move(symbol);
  s.category = std::move(category);
  s.box_pose.position = box.center;
  s.box_pose.yaw = box.yaw;
  s.pose = s.box_pose;
  s.box_size = box.size;
  return s;
}

features::OrientedBox ObjectState::box() const {
  features::OrientedBox b;
  b.center = box_pose.position;
  b.size = box_size;
  b.yaw = box_pose.yaw;
  return b;
}

namespace {

std::string capitalised(const std::string& symbol) {
  std::string s = symbol;
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

}  // namespace

std::string pose_name(const std::string& symbol, int revision) {
  return "pose" + capitalised(symbol) + "_" + std::to_string(revision);
}
std::string box_name(const std::string& symbol, int revision) {
  return "bBox" + capitalised(symbol) + "_" + std::to_string(revision);
}
std::string box_pose_name(const std::string& symbol, int revision) {
  return "poseBB" + capitalised(symbol) + "_" + std::to_string(revision);
}

Fluent make_pose_fluent(const std::string& instance, const Pose& pose, double t) {
  Fluent f;
  f.class_name = "Pose";
  f.instance = instance;
  f.start_time = t;
  auto add = [&f](const char* name, double v) { f.properties.push_back({name, "xsd:float", v}); };
  add("hasX", pose.position.x());
  add("hasY", pose.position.y());
  add("hasZ", pose.position.z());
  if (pose.roll != 0.0) add("hasRoll", pose.roll);
  if (pose.pitch != 0.0) add("hasPitch", pose.pitch);
  add("hasYaw", pose.yaw);
  return f;
}

Fluent make_box_fluent(const std::string& instance, const std::string& box_pose_instance, const Eigen::Vector3d& size,
                       double t) {
  Fluent f;
  f.class_name = "BBox";
  f.instance = instance;
  f.start_time = t;
  f.properties.push_back({"hasPose", "Pose", box_pose_instance});
  f.properties.push_back({"hasXSize", "xsd:float", size.x()});
  f.properties.push_back({"hasYSize", "xsd:float", size.y()});
  f.properties.push_back({"hasZSize", "xsd:float", size.z()});
  return f;
}

Pose pose_of(const Fluent& f) {
  Pose p;
  p.position = {f.number_or("hasX"), f.number_or("hasY"), f.number_or("hasZ")};
  p.roll = f.number_or("hasRoll");
  p.pitch = f.number_or("hasPitch");
  p.yaw = f.number_or("hasYaw");
  return p;
}

}  // namespace anchoring
