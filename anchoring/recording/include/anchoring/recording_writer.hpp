#pragma once
// Writes a recording directory (docs/anchoring/recording-format.md, version 1):
// recording.jsonl plus clouds/*.pcd. The JSON-lines file is written to a
// temporary file and renamed into place by close(); a writer destroyed without
// close() removes its temporary file, so no half-written recording is left.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>

#include "anchoring/recording.hpp"
#include "features/organized_cloud.hpp"
#include "pgm/output_file.hpp"

namespace anchoring {

/// Inconsistent input to the writer (it would produce an unreadable file).
class RecordingWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RecordingWriter {
 public:
  /// Creates `directory` (and clouds/ on the first cloud) and writes the header.
  RecordingWriter(std::filesystem::path directory, RecordingHeader header);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Writes a frame. With `cloud`, the cloud is written as a PCD file under
  /// clouds/ (named after the frame's index unless frame.cloud names a path)
  /// and the frame references it; the header must have a camera.
  /// Throws RecordingWriteError on stamps that do not increase, confidence
  /// vectors of the wrong length or a cloud of the wrong size.
  void write(const Frame& frame, const features::OrganizedCloud* cloud = nullptr);
  void write(const FluentLine& fluent);
  void write(const TruthLine& truth);
  void write(const RecordingItem& item, const features::OrganizedCloud* cloud = nullptr);

  /// Flushes and renames the file into place. Further writes are errors.
  void close();

  std::int64_t frames_written() const { return frames_; }
  std::int64_t clouds_written() const { return clouds_; }
  /// Bytes of the JSON lines and of the clouds written so far.
  std::uintmax_t bytes_written() const;

 private:
  void write_line(const std::string& text, double stamp, bool is_frame);

  std::filesystem::path directory_;
  std::filesystem::path final_path_;
  RecordingHeader header_;
  std::unique_ptr<pgm::OutputFile> out_;
  bool closed_ = false;
  std::optional<double> last_frame_stamp_;
  std::optional<double> last_stamp_;
  std::int64_t frames_ = 0;
  std::int64_t clouds_ = 0;
  std::uintmax_t json_bytes_ = 0;
  std::uintmax_t cloud_bytes_ = 0;
};

}  // namespace anchoring
