// The only translation unit that includes PCL (it compiles slowly).
#include "anchoring/point_cloud_io.hpp"

#include <charconv>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "pgm/output_file.hpp"

namespace anchoring {

namespace {

void check_size(const std::filesystem::path& path, int width, int height, const CameraIntrinsics& camera) {
  if (width != camera.width || height != camera.height) {
    throw PointCloudError("cloud '" + path.string() + "' is " + std::to_string(width) + "x" + std::to_string(height) +
                          " but the camera is " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
}

[[noreturn]] void bad_pcd(const std::filesystem::path& path, const std::string& problem) {
  throw PointCloudError("cloud file '" + path.string() + "': " + problem);
}

// What our own reading of a PCD header found.
struct PcdHeader {
  int width = -1;
  int height = -1;
  bool xyz_floats = false;  // x, y and z are fields of one 4-byte float each
};

bool parse_count(const std::string& token, long max, long& value) {
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size() && value >= 0 && value <= max;
}

// PCL's header parser indexes the tokens of a line without checking them (a
// bare "DATA" line throws std::out_of_range), sizes its buffer from the
// header before reading any data, and trusts the sizes a compressed block
// states. So the header is read here first, and PCL is handed only files
// whose header is complete and whose data the file can actually hold.
PcdHeader check_pcd_header(const std::filesystem::path& path) {
  constexpr std::size_t kMaxHeaderBytes = 64 * 1024;
  constexpr long kMaxPointBytes = 1024;  // all fields of one point
  constexpr long kMaxCount = 256;        // elements of one field
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) bad_pcd(path, "does not exist or is not a regular file");
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec) bad_pcd(path, "cannot read its size: " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) bad_pcd(path, "cannot be opened");

  std::vector<std::string> fields, types;
  std::vector<long> sizes, counts;
  long width = -1, height = -1, points = -1;
  std::string data;
  std::set<std::string> seen_keys;
  std::size_t offset = 0;
  std::string line;
  int number = 0;
  while (data.empty() && std::getline(in, line)) {
    ++number;
    offset += line.size() + 1;
    if (offset > kMaxHeaderBytes) bad_pcd(path, "no DATA line in the first 64 KiB");
    const std::string where = "header line " + std::to_string(number) + ": ";
    std::istringstream words(line);
    std::vector<std::string> t;
    for (std::string w; words >> w;) t.push_back(w);
    // PCL 1.13 stops reading the header at a line of only white space (even
    // a lone "\r") and then dereferences a null pointer; it splits on space,
    // tab and CR only, so other control characters would make it see other
    // tokens than these.
    if (t.empty() && !line.empty()) bad_pcd(path, where + "a line of only white space");
    if (t.empty() || t[0][0] == '#') continue;
    for (const char c : line) {
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') {
        bad_pcd(path, where + "a control character in the header");
      }
    }
    const std::string key = t[0];
    t.erase(t.begin());
    // PCL reads a repeated entry again over the first, and a second FIELDS
    // line makes it use freed memory (PCL 1.13): each entry once.
    if (!seen_keys.insert(key == "COLUMNS" ? "FIELDS" : key).second) {
      bad_pcd(path, where + key + " appears a second time");
    }
    auto one_count = [&](long max) {
      long v = 0;
      if (t.size() != 1 || !parse_count(t[0], max, v)) {
        bad_pcd(path, where + key + " must be one integer in [0, " + std::to_string(max) + "]");
      }
      return v;
    };
    if (key == "VERSION") {
      continue;
    } else if (key == "VIEWPOINT") {
      bool numbers = t.size() == 7;
      for (const auto& w : t) {
        double v = 0.0;
        const auto [end, err] = std::from_chars(w.data(), w.data() + w.size(), v);
        numbers = numbers && err == std::errc() && end == w.data() + w.size();
      }
      if (!numbers) bad_pcd(path, where + "VIEWPOINT must be 7 numbers");
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (t.empty()) bad_pcd(path, where + key + " names no field");
      if (t.size() > static_cast<std::size_t>(kMaxPointBytes)) bad_pcd(path, where + "more than 1024 fields");
      for (std::size_t a = 0; a < t.size(); ++a) {
        for (std::size_t b = a + 1; b < t.size(); ++b) {
          if (t[a] == t[b]) bad_pcd(path, where + "field '" + t[a] + "' listed twice");
        }
      }
      fields = t;
    } else if (key == "SIZE" || key == "COUNT") {
      std::vector<long>& out = key == "SIZE" ? sizes : counts;
      out.clear();
      for (const auto& w : t) {
        long v = 0;
        if (!parse_count(w, kMaxCount, v) || v == 0 || (key == "SIZE" && v != 1 && v != 2 && v != 4 && v != 8)) {
          bad_pcd(path, where + "bad " + key + " '" + w + "'");
        }
        out.push_back(v);
      }
    } else if (key == "TYPE") {
      for (const auto& w : t) {
        if (w != "I" && w != "U" && w != "F") bad_pcd(path, where + "bad TYPE '" + w + "' (expected I, U or F)");
      }
      types = t;
      if (types.empty()) bad_pcd(path, where + "TYPE lists no type");
    } else if (key == "WIDTH") {
      width = one_count(kMaxImageSide);
    } else if (key == "HEIGHT") {
      height = one_count(kMaxImageSide);
    } else if (key == "POINTS") {
      points = one_count(kMaxImagePixels);
    } else if (key == "DATA") {
      if (t.size() != 1 || (t[0] != "ascii" && t[0] != "binary" && t[0] != "binary_compressed")) {
        bad_pcd(path, where + "DATA must be followed by ascii, binary or binary_compressed");
      }
      data = t[0];
    } else {
      bad_pcd(path, where + "unknown header entry '" + key + "'");
    }
  }
  if (data.empty()) bad_pcd(path, "the header has no DATA line");
  if (fields.empty()) bad_pcd(path, "the header has no FIELDS line");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size()) {
    bad_pcd(path, "FIELDS, SIZE, TYPE and COUNT list different numbers of entries");
  }
  if (width < 0 || height < 0) bad_pcd(path, "the header needs WIDTH and HEIGHT");
  if (width * height > kMaxImagePixels) {
    bad_pcd(path, std::to_string(width) + "x" + std::to_string(height) + " is larger than " +
                      std::to_string(kMaxImagePixels) + " points");
  }
  if (points != width * height) bad_pcd(path, "POINTS is not WIDTH x HEIGHT");
  long point_bytes = 0;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    if (types[f] == "F" && sizes[f] != 4 && sizes[f] != 8) bad_pcd(path, "a field of TYPE F must have SIZE 4 or 8");
    point_bytes += sizes[f] * counts[f];
  }
  if (point_bytes > kMaxPointBytes) bad_pcd(path, "a point of more than 1024 bytes");
  const auto data_bytes = static_cast<std::uintmax_t>(points) * static_cast<std::uintmax_t>(point_bytes);
  const std::uintmax_t left = file_size > offset ? file_size - offset : 0;
  if (data == "binary" && left < data_bytes) {
    bad_pcd(path, "the header declares " + std::to_string(data_bytes) + " bytes of points but only " +
                      std::to_string(left) + " follow");
  }
  if (data == "ascii" && left < static_cast<std::uintmax_t>(points)) {
    bad_pcd(path, "the header declares " + std::to_string(points) + " points but only " + std::to_string(left) +
                      " bytes follow");
  }
  if (data == "binary_compressed") {
    // Two little-endian 32-bit sizes, then the LZF block. LZF expands at
    // most 88-fold: more is a lie PCL would allocate for.
    unsigned char sizes_bytes[8] = {};
    in.clear();
    in.seekg(static_cast<std::streamoff>(offset));
    if (left < 8 || !in.read(reinterpret_cast<char*>(sizes_bytes), 8)) bad_pcd(path, "the compressed block is missing");
    auto u32 = [&](int at) {
      return static_cast<std::uintmax_t>(sizes_bytes[at]) | static_cast<std::uintmax_t>(sizes_bytes[at + 1]) << 8 |
             static_cast<std::uintmax_t>(sizes_bytes[at + 2]) << 16 |
             static_cast<std::uintmax_t>(sizes_bytes[at + 3]) << 24;
    };
    const std::uintmax_t compressed = u32(0), uncompressed = u32(4);
    if (compressed > left - 8) bad_pcd(path, "the compressed block is longer than the file");
    if (uncompressed != data_bytes) bad_pcd(path, "the compressed block does not hold WIDTH x HEIGHT points");
    if (uncompressed > 100 * compressed + 1024) bad_pcd(path, "the compressed block cannot expand to its stated size");
  }
  PcdHeader h;
  h.width = static_cast<int>(width);
  h.height = static_cast<int>(height);
  int xyz = 0;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    if ((fields[f] == "x" || fields[f] == "y" || fields[f] == "z") && types[f] == "F" && sizes[f] == 4 &&
        counts[f] == 1) {
      ++xyz;
    }
  }
  h.xyz_floats = xyz == 3;
  return h;
}

}  // namespace

PcdSize read_pcd_size(const std::filesystem::path& path) {
  const PcdHeader h = check_pcd_header(path);
  return {h.width, h.height};
}

features::OrganizedCloud read_point_cloud(const std::filesystem::path& path, const CameraIntrinsics& camera) {
  const PcdHeader h = check_pcd_header(path);
  check_size(path, h.width, h.height, camera);
  if (!h.xyz_floats) bad_pcd(path, "needs x, y and z fields of type F, size 4, count 1");
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  try {
    if (reader.read(path.string(), blob) < 0) bad_pcd(path, "PCL cannot read it");
  } catch (const PointCloudError&) {
    throw;
  } catch (const std::exception& e) {  // PCL's own exceptions and the standard library's
    bad_pcd(path, std::string("PCL cannot read it: ") + e.what());
  }
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : blob.fields) {
    has_x |= f.name == "x";
    has_y |= f.name == "y";
    has_z |= f.name == "z";
  }
  if (!(has_x && has_y && has_z)) throw PointCloudError("cloud file '" + path.string() + "' has no x y z fields");
  check_size(path, static_cast<int>(blob.width), static_cast<int>(blob.height), camera);
  if (blob.data.size() < static_cast<std::size_t>(blob.row_step) * blob.height ||
      blob.row_step < static_cast<std::size_t>(blob.point_step) * blob.width) {
    bad_pcd(path, "PCL read fewer bytes of points than WIDTH x HEIGHT");
  }
  pcl::PointCloud<pcl::PointXYZ> pc;
  pcl::fromPCLPointCloud2(blob, pc);
  check_size(path, static_cast<int>(pc.width), static_cast<int>(pc.height), camera);
  features::OrganizedCloud cloud(camera.width, camera.height);
  if (pc.points.size() != cloud.points.size()) bad_pcd(path, "PCL read a different number of points");
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    cloud.points[i] = Eigen::Vector3f(pc.points[i].x, pc.points[i].y, pc.points[i].z);
  }
  return cloud;
}

void write_point_cloud(const std::filesystem::path& path, const features::OrganizedCloud& cloud,
                       const CameraIntrinsics& camera) {
  check_size(path, cloud.width, cloud.height, camera);
  if (cloud.points.size() != static_cast<std::size_t>(cloud.width) * static_cast<std::size_t>(cloud.height)) {
    throw PointCloudError("cloud for '" + path.string() + "' has " + std::to_string(cloud.points.size()) +
                          " points, expected width x height");
  }
  pcl::PointCloud<pcl::PointXYZ> pc(static_cast<std::uint32_t>(cloud.width), static_cast<std::uint32_t>(cloud.height));
  pc.is_dense = false;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    pc.points[i] = pcl::PointXYZ(cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z());
  }
  try {
    pgm::OutputFile out(path);
    if (pcl::io::savePCDFileBinaryCompressed(out.path_for_writing().string(), pc) < 0) {
      throw PointCloudError("cannot write cloud file '" + path.string() + "'");
    }
    out.commit();
  } catch (const pgm::OutputError& e) {
    throw PointCloudError(e.what());
  }
}

}  // namespace anchoring
