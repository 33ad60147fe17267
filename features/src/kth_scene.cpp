#include "features/kth_scene.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>

namespace features {

namespace {

namespace pt = boost::property_tree;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

class FieldReader {
 public:
  FieldReader(const std::string& source, std::string where) : source_(source), where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw KthFormatError(source_ + ": " + (where_.empty() ? "" : where_ + ": ") + what);
  }

  const pt::ptree& child(const pt::ptree& node, const std::string& path) const {
    const auto c = node.get_child_optional(pt::ptree::path_type(path, '.'));
    if (!c) fail("missing field <" + path + ">");
    return *c;
  }

  std::string text(const pt::ptree& node, const std::string& path) const { return trim(child(node, path).data()); }

  double number(const pt::ptree& node, const std::string& path) const {
    const std::string s = text(node, path);
    if (s.empty()) fail("field <" + path + "> is empty, expected a number");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
      fail("field <" + path + "> is '" + s + "', expected a finite number");
    }
    return v;
  }

  // A length or position in metres: finite and within kKthMaxCoordinate, so
  // that the squares and products of the features cannot overflow.
  double coordinate(const pt::ptree& node, const std::string& path) const {
    const double v = number(node, path);
    if (std::abs(v) > kKthMaxCoordinate) {
      fail("field <" + path + "> is '" + text(node, path) + "', expected metres within +-" +
           std::to_string(static_cast<long>(kKthMaxCoordinate)));
    }
    return v;
  }

 private:
  const std::string& source_;
  std::string where_;
};

bool is_digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

std::string kth_category(std::string_view name) {
  std::size_t end = name.size();
  while (end > 0 && is_digit(name[end - 1])) --end;
  if (end == 0) return std::string(name);
  return std::string(name.substr(0, end));
}

std::string kth_desk_of(std::string_view file_name) {
  std::string stem(file_name);
  if (const auto slash = stem.find_last_of('/'); slash != std::string::npos) stem = stem.substr(slash + 1);
  if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".xml") == 0) stem.resize(stem.size() - 4);
  if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".pcd") == 0) stem.resize(stem.size() - 4);
  // The date dd-mm-yy, preceded by '-'.
  for (std::size_t i = 1; i + 8 <= stem.size(); ++i) {
    const std::string_view s(stem.data() + i, 8);
    if (stem[i - 1] == '-' && is_digit(s[0]) && is_digit(s[1]) && s[2] == '-' && is_digit(s[3]) && is_digit(s[4]) &&
        s[5] == '-' && is_digit(s[6]) && is_digit(s[7]) && (i + 8 == stem.size() || !is_digit(stem[i + 8]))) {
      return stem.substr(0, i - 1);
    }
  }
  return stem;
}

OrientedBox kth_box_from_corner(double x, double y, double z, double yaw, double length, double width, double height) {
  OrientedBox b;
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const double hl = 0.5 * length;
  const double hw = 0.5 * width;
  b.center = Eigen::Vector3d(x + c * hl - s * hw, y + s * hl + c * hw, z + 0.5 * height);
  b.size = Eigen::Vector3d(length, width, height);
  b.yaw = yaw;
  return b;
}

namespace {

// Boost's XML parser (rapidxml) and the tree it builds recurse once per
// nesting level: a deep enough file overflows the stack. The scene files
// nest five levels; anything past kMaxNesting is refused before parsing.
// The count is of tags outside comments and declarations; a quoted '>' in
// an attribute may make it overestimate, never underestimate.
constexpr int kMaxNesting = 256;

bool nests_too_deep(const std::string& text) {
  int depth = 0;
  for (std::size_t p = text.find('<'); p != std::string::npos; p = text.find('<', p + 1)) {
    if (p + 1 >= text.size()) break;
    const char c = text[p + 1];
    if (c == '/') {
      --depth;
    } else if (c == '!' || c == '?') {
      const char* end = text.compare(p, 4, "<!--") == 0 ? "-->" : ">";
      const std::size_t q = text.find(end, p + 1);
      if (q == std::string::npos) break;
      p = q;
    } else {
      const std::size_t q = text.find('>', p + 1);
      if (q == std::string::npos) break;
      if (text[q - 1] != '/') ++depth;
      if (depth > kMaxNesting) return true;
      p = q;
    }
  }
  return false;
}

}  // namespace

KthScene parse_kth_scene(std::istream& in, const std::string& source) {
  std::string text;
  try {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::ios_base::failure& e) {
    throw KthFormatError(source + ": cannot read the file: " + e.what());
  }
  if (in.bad()) throw KthFormatError(source + ": cannot read the file");
  if (nests_too_deep(text)) {
    throw KthFormatError(source + ": elements nest deeper than " + std::to_string(kMaxNesting) + " levels");
  }
  pt::ptree tree;
  try {
    std::istringstream xml(text);
    pt::read_xml(xml, tree, pt::xml_parser::trim_whitespace);
  } catch (const pt::xml_parser_error& e) {
    throw KthFormatError(source + ":" + std::to_string(e.line()) + ": malformed XML: " + e.message());
  } catch (const std::bad_alloc&) {
    throw KthFormatError(source + ": out of memory while parsing the XML");
  }
  KthScene scene;
  scene.source = source;
  scene.desk = kth_desk_of(source);
  const FieldReader top(source, "");
  const pt::ptree& scenario = top.child(tree, "scenario");
  scene.length = top.coordinate(scenario, "dimensions.length");
  scene.width = top.coordinate(scenario, "dimensions.width");
  if (!(scene.length > 0.0) || !(scene.width > 0.0)) {
    top.fail("table <dimensions> must be positive, found length " + std::to_string(scene.length) + " and width " +
             std::to_string(scene.width));
  }
  scene.table =
      Table::from_polygon({{0.0, 0.0}, {scene.length, 0.0}, {scene.length, scene.width}, {0.0, scene.width}}, 0.0);

  const pt::ptree& all = top.child(scenario, "allObjects");
  std::optional<long> declared;
  if (all.get_child_optional("numberOfObjects")) {
    const double n = top.number(all, "numberOfObjects");
    if (n < 0 || n != std::floor(n) || n > std::numeric_limits<int>::max()) {
      top.fail("<allObjects.numberOfObjects> must be a count");
    }
    declared = static_cast<long>(n);
  }
  int index = 0;
  for (const auto& [tag, node] : all) {
    if (tag != "object") continue;
    ++index;
    const FieldReader pre(source, "object " + std::to_string(index));
    KthObject obj;
    obj.name = pre.text(node, "name");
    if (obj.name.empty()) pre.fail("field <name> is empty");
    const FieldReader r(source, "object " + std::to_string(index) + " (" + obj.name + ")");
    obj.category = kth_category(obj.name);
    const double x = r.coordinate(node, "pose.x");
    const double y = r.coordinate(node, "pose.y");
    const double z = r.coordinate(node, "pose.z");
    obj.roll = r.number(node, "pose.roll");
    obj.pitch = r.number(node, "pose.pitch");
    const double yaw = r.number(node, "pose.yaw");
    const double l = r.coordinate(node, "dimensions.length");
    const double w = r.coordinate(node, "dimensions.width");
    const double h = r.coordinate(node, "dimensions.height");
    if (l < 0.0 || w < 0.0 || h < 0.0) r.fail("box <dimensions> must not be negative");
    obj.box = kth_box_from_corner(x, y, z, yaw, l, w, h);
    scene.objects.push_back(std::move(obj));
  }
  scene.declared_object_count = declared ? static_cast<int>(*declared) : -1;
  return scene;
}

KthScene read_kth_scene(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw KthFormatError(file.string() + ": is a directory, expected a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw KthFormatError(file.string() + ": cannot open the file");
  KthScene s = parse_kth_scene(in, file.string());
  s.source = file.filename().string();
  return s;
}

std::vector<KthScene> read_kth_directory(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) throw KthFormatError(dir.string() + ": cannot read the directory: " + ec.message());
  for (const auto& entry : it) {
    if (entry.is_regular_file() && entry.path().extension() == ".xml") files.push_back(entry.path());
  }
  if (files.empty()) throw KthFormatError(dir.string() + ": no .xml scene files in the directory");
  std::sort(files.begin(), files.end());
  std::vector<KthScene> scenes;
  scenes.reserve(files.size());
  for (const auto& f : files) scenes.push_back(read_kth_scene(f));
  return scenes;
}

}  // namespace features
