#pragma once
// Reader for the KTH-3D-TOTAL desk annotation format (one <scenario> per XML
// file): the table's length x width and, per object, a name, a pose and the
// dimensions of its box. See docs/features/kth-desk-scenes.md.
//
// Frame: the table frame of the files, z up, z = 0 on the table top; the table
// polygon is the rectangle (0, 0), (length, 0), (length, width), (0, width),
// its height 0.
//
// Pose: the data show that an object's (x, y) is a CORNER of its box, not the
// centre: the box spans length along the direction yaw and width along
// yaw + pi/2 from (x, y), and z is the bottom face's height. With that reading
// 188 of the 225 boxes of the 42 scenes lie entirely inside length x width
// (mean overhang 6 mm, the largest 0.11 m, all of it lamps and monitors at the
// back edge); read as centres only 153 do (mean overhang 47 mm, largest
// 0.37 m). Hence box.center = (x, y, z) + R(yaw) (length/2, width/2, height/2)
// and box.size = (length, width, height), box.yaw = yaw. Roll and pitch are
// read but ignored (six objects carry roll ~ 2 pi or a 1 degree pitch).

#include <filesystem>
#include <istream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "features/oriented_box.hpp"
#include "features/table.hpp"

namespace features {

/// Largest magnitude of a position or length in a scene file, metres. A desk
/// scene spans a few metres; anything beyond this bound is a broken file, and
/// the bound keeps squares and products in the features far from overflow
/// (a position of 1e308 would otherwise give an infinite distance).
inline constexpr double kKthMaxCoordinate = 1e6;

/// Malformed file: the message names the file and, where known, the line or
/// the missing / bad field.
class KthFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct KthObject {
  std::string name;      // as in the file, e.g. "Monitor2"
  std::string category;  // instance suffix removed, e.g. "Monitor"
  OrientedBox box;       // map (table) frame, centred (see above)
  double roll = 0.0;     // as in the file, radians (ignored by the box)
  double pitch = 0.0;
};

struct KthScene {
  std::string source;   // file name (or the name given to parse_kth_scene)
  std::string desk;     // kth_desk_of(source)
  double length = 0.0;  // table extent along x, metres
  double width = 0.0;   // table extent along y, metres
  Table table;          // the length x width rectangle at height 0
  std::vector<KthObject> objects;
  /// <allObjects><numberOfObjects> as written, -1 when absent. Informational:
  /// the <object> entries are authoritative (606-alejandro-27-06-13-morning
  /// declares 5 objects and lists 4).
  int declared_object_count = -1;
};

/// Category of an object name: the name without trailing digits ("Pen3" ->
/// "Pen"); a name of digits only is returned unchanged.
std::string kth_category(std::string_view name);

/// Desk of a scene file name: the part before the date dd-mm-yy, without the
/// joining '-' ("606-michele-24-06-13-morning.xml" -> "606-michele",
/// "710-21-06-13-afternoon" -> "710"). A name without a date: its stem.
std::string kth_desk_of(std::string_view file_name);

/// The box of an object from the file's corner pose and dimensions.
OrientedBox kth_box_from_corner(double x, double y, double z, double yaw, double length, double width, double height);

/// Parses one scenario; `source` names the input in error messages and sets
/// KthScene::source / desk. Throws KthFormatError, also for a position or
/// length beyond kKthMaxCoordinate.
KthScene parse_kth_scene(std::istream& in, const std::string& source);

/// Reads one scenario file. Throws KthFormatError (also when it cannot be opened).
KthScene read_kth_scene(const std::filesystem::path& file);

/// Every *.xml file of `dir` in file-name order. Throws KthFormatError when
/// the directory cannot be read or holds no .xml file.
std::vector<KthScene> read_kth_directory(const std::filesystem::path& dir);

}  // namespace features
