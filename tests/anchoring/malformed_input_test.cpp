// Recording and PCD headers that once made the readers allocate gigabytes or
// let a library's exception escape: each is rejected with an error naming
// the file.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "anchoring/camera.hpp"
#include "anchoring/point_cloud_io.hpp"
#include "anchoring/recording_reader.hpp"

namespace anchoring {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("malformed_input_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string header_with_camera(const std::string& width, const std::string& height) {
  return R"({"type": "header", "format": "anchoring-recording", "version": 1, "scene": "s", )"
         R"("categories": ["a"], "camera": {"width": )" +
         width + R"(, "height": )" + height +
         R"(, "fx": 3.0, "fy": 3.0, "cx": 1.5, "cy": 1.0, "min_depth": 0.3, "max_depth": 4.0}})";
}

// Opening a recording whose header is `header` fails at line 1 with `part`.
void expect_header_error(const std::string& name, const std::string& header, const std::string& part) {
  const fs::path dir = fresh_dir(name);
  std::ofstream(dir / "recording.jsonl") << header << '\n';
  try {
    RecordingReader reader(dir);
    ADD_FAILURE() << "no error for " << header;
  } catch (const RecordingError& e) {
    EXPECT_EQ(e.line(), 1) << e.what();
    EXPECT_NE(e.problem().find(part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind((dir / "recording.jsonl").string() + ":1: ", 0), 0u) << e.what();
  }
}

TEST(RecordingReader, RejectsACameraLargerThanTheLargestSupportedImage) {
  expect_header_error("huge_camera", header_with_camera("100000", "100000"), "100000x100000 is larger");
  expect_header_error("wide_camera", header_with_camera("20000", "1"), "20000x1 is larger");
  expect_header_error("many_pixels", header_with_camera("10000", "10000"), "10000x10000 is larger");
}

TEST(RecordingReader, RejectsCameraSidesThatDoNotFitAnInt) {
  // 2^32 + 1 read as an int was 1.
  expect_header_error("int_camera", header_with_camera("4294967297", "1"), "is larger");
  expect_header_error("uint64_camera", header_with_camera("18446744073709551615", "1"), "too large");
}

TEST(RecordingReader, ARecordingFileThatIsADirectoryIsAnErrorNamingIt) {
  const fs::path dir = fresh_dir("jsonl_directory");
  fs::create_directories(dir / "recording.jsonl");
  try {
    RecordingReader reader(dir);
    ADD_FAILURE() << "no error";
  } catch (const RecordingError& e) {
    EXPECT_EQ(e.file(), dir / "recording.jsonl");
    EXPECT_NE(e.problem().find("is a directory"), std::string::npos) << e.what();
  }
}

fs::path write_pcd(const std::string& name, const std::string& header, const std::string& data = "") {
  const fs::path path = fresh_dir(name) / "cloud.pcd";
  std::ofstream(path, std::ios::binary) << header << data;
  return path;
}

std::string pcd_header(const std::string& width, const std::string& height, const std::string& points,
                       const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
         "TYPE F F F\nCOUNT 1 1 1\nWIDTH " +
         width + "\nHEIGHT " + height + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

CameraIntrinsics camera_of(int width, int height) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  return k;
}

// Both readers of `path` throw a PointCloudError naming it, with `part`.
void expect_pcd_error(const fs::path& path, const CameraIntrinsics& camera, const std::string& part) {
  for (int whole = 0; whole < 2; ++whole) {
    try {
      if (whole) {
        read_point_cloud(path, camera);
      } else {
        read_pcd_size(path);
      }
      ADD_FAILURE() << "no error from " << (whole ? "read_point_cloud" : "read_pcd_size");
    } catch (const PointCloudError& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  }
}

#ifdef CA_HAVE_PCL

TEST(PointCloudIo, ABareDataLineIsAnErrorNamingTheFile) {
  std::string header = pcd_header("4", "3", "12", "ascii");
  header.replace(header.find("DATA ascii"), 10, "DATA");
  expect_pcd_error(write_pcd("bare_data", header), camera_of(4, 3), "DATA must be followed by");
}

TEST(PointCloudIo, RejectsAHeaderClaimingMorePointsThanSupported) {
  const auto path = write_pcd("huge", pcd_header("100000", "100000", "10000000000", "binary"), "0123456789ab");
  expect_pcd_error(path, camera_of(100000, 100000), "WIDTH must be one integer in [0, 16384]");
  const auto many = write_pcd("many", pcd_header("16384", "16384", "1", "binary"), "0123456789ab");
  expect_pcd_error(many, camera_of(16384, 16384), "16384x16384 is larger");
}

TEST(PointCloudIo, RejectsDataShorterThanTheHeaderDeclares) {
  const auto binary = write_pcd("short_binary", pcd_header("4096", "4096", "16777216", "binary"), "0123456789ab");
  expect_pcd_error(binary, camera_of(4096, 4096), "only 12 follow");
  const auto ascii = write_pcd("short_ascii", pcd_header("4096", "4096", "16777216", "ascii"), "1 2 3\n");
  expect_pcd_error(ascii, camera_of(4096, 4096), "only 6 bytes follow");
}

TEST(PointCloudIo, RejectsCompressedBlocksWhoseSizesLie) {
  // 4 x 3 points of 12 bytes: 144 bytes uncompressed.
  auto block = [](std::uint32_t compressed, std::uint32_t uncompressed, std::size_t bytes) {
    std::string s(8, '\0');
    for (int i = 0; i < 4; ++i) {
      s[static_cast<std::size_t>(i)] = static_cast<char>((compressed >> (8 * i)) & 0xff);
      s[static_cast<std::size_t>(4 + i)] = static_cast<char>((uncompressed >> (8 * i)) & 0xff);
    }
    return s + std::string(bytes, '\0');
  };
  const std::string header = pcd_header("4", "3", "12", "binary_compressed");
  expect_pcd_error(write_pcd("long_block", header, block(4000000000u, 144, 16)), camera_of(4, 3),
                   "longer than the file");
  expect_pcd_error(write_pcd("wrong_size", header, block(16, 4000000000u, 16)), camera_of(4, 3),
                   "does not hold WIDTH x HEIGHT points");
}

TEST(PointCloudIo, RejectsHeadersPclWouldMisread) {
  std::string no_size = pcd_header("4", "3", "12", "ascii");
  no_size.replace(no_size.find("SIZE 4 4 4"), 10, "SIZE 4 4");
  expect_pcd_error(write_pcd("no_size", no_size), camera_of(4, 3), "different numbers of entries");
  std::string viewpoint = pcd_header("4", "3", "12", "ascii");
  viewpoint.replace(viewpoint.find("VIEWPOINT 0 0 0 1 0 0 0"), 23, "VIEWPOINT 0 0");
  expect_pcd_error(write_pcd("viewpoint", viewpoint), camera_of(4, 3), "VIEWPOINT must be 7 numbers");
  expect_pcd_error(write_pcd("points", pcd_header("4", "3", "11", "ascii")), camera_of(4, 3),
                   "POINTS is not WIDTH x HEIGHT");
}

TEST(PointCloudIo, RejectsRepeatedHeaderEntriesAndFields) {
  // A second FIELDS line made PCL 1.13 read freed memory (found by the pcd fuzzer).
  std::string twice = pcd_header("4", "3", "12", "ascii");
  twice.insert(twice.find("FIELDS"), "FIELDS a b c\n");
  expect_pcd_error(write_pcd("fields_twice", twice, "0 0 0\n"), camera_of(4, 3), "FIELDS appears a second time");
  std::string columns = pcd_header("4", "3", "12", "ascii");
  columns.insert(columns.find("SIZE"), "COLUMNS x y z\n");
  expect_pcd_error(write_pcd("columns", columns), camera_of(4, 3), "COLUMNS appears a second time");
  std::string same = pcd_header("4", "3", "12", "ascii");
  same.replace(same.find("FIELDS x y z"), 12, "FIELDS x y x");
  expect_pcd_error(write_pcd("same_field", same), camera_of(4, 3), "field 'x' listed twice");
}

TEST(PointCloudIo, RejectsHeaderLinesOfOnlyWhiteSpaceAndControlCharacters) {
  // PCL 1.13 dereferenced a null pointer after a header line of only white
  // space (found by the pcd fuzzer with a form feed; a CRLF blank line does it too).
  for (const std::string blank : {"   ", "\t", "\r", "\f"}) {
    std::string header = pcd_header("4", "3", "12", "ascii");
    header.insert(header.find("FIELDS"), blank + "\n");
    expect_pcd_error(write_pcd("blank", header, "0 0 0\n"), camera_of(4, 3),
                     "header line 3: a line of only white space");
  }
  std::string control = pcd_header("4", "3", "12", "ascii");
  control.replace(control.find("FIELDS x y z"), 12, "FIELDS x\vy z");
  expect_pcd_error(write_pcd("control", control), camera_of(4, 3), "a control character in the header");
  std::string empty_line = pcd_header("4", "3", "12", "ascii");
  empty_line.insert(empty_line.find("FIELDS"), "\n");
  EXPECT_EQ(read_pcd_size(write_pcd("empty_line", empty_line, std::string(12 * 6, '0'))).width, 4);
}

TEST(PointCloudIo, ADirectoryIsAnErrorNamingIt) {
  const auto dir = fresh_dir("directory") / "cloud.pcd";
  fs::create_directories(dir);
  expect_pcd_error(dir, camera_of(4, 3), "not a regular file");
}

#endif  // CA_HAVE_PCL

}  // namespace
}  // namespace anchoring
