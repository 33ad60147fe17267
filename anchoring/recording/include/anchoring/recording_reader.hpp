#pragma once
// A streaming reader for recording directories (docs/anchoring/recording-format.md).
// The header is read on open; next() then parses one line at a time, so a long
// recording is never held in memory.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "anchoring/recording.hpp"
#include "anchoring/recording_source.hpp"
#include "features/organized_cloud.hpp"

namespace anchoring {

/// A malformed recording: names the file, the line (1-based; 0 when the
/// problem is not tied to a line) and the problem. what() is
/// "<file>:<line>: <problem>".
class RecordingError : public std::runtime_error {
 public:
  RecordingError(std::filesystem::path file, std::int64_t line, const std::string& problem);
  const std::filesystem::path& file() const { return file_; }
  std::int64_t line() const { return line_; }
  const std::string& problem() const { return problem_; }

 private:
  std::filesystem::path file_;
  std::int64_t line_;
  std::string problem_;
};

/// The JSON-lines file of the recording in `directory`.
std::filesystem::path recording_file(const std::filesystem::path& directory);

/// Why `scene` cannot name a file (empty when it can): a scene name becomes
/// part of output file names, so it may not be "." or "..", hold a
/// path separator ('/' or '\\') or a control character.
std::string scene_name_problem(const std::string& scene);

/// Why `cloud` (a frame's cloud path) does not stay inside the recording
/// directory (empty when it does): it must be relative, and no ".." may lead
/// out of the directory.
std::string cloud_path_problem(const std::string& cloud);

struct RecordingReaderOptions {
  /// Check every referenced cloud when its frame is read: the file must exist
  /// and its PCD header must state the camera's width x height. Costs one
  /// small header read per cloud.
  bool check_clouds = true;
};

class RecordingReader : public RecordingSource {
 public:
  /// Opens `<directory>/recording.jsonl` and reads and validates its header.
  /// Throws RecordingError when the directory, the file or the header is bad.
  explicit RecordingReader(std::filesystem::path directory, RecordingReaderOptions options = {});

  const RecordingHeader& header() const override { return header_; }
  const std::filesystem::path& directory() const { return directory_; }
  /// Path of the JSON-lines file.
  const std::filesystem::path& file() const { return file_; }

  /// The next item in file order, or empty at the end of the file. Throws
  /// RecordingError (file, line, problem) on the first malformed line; the
  /// reader is unusable afterwards.
  std::optional<RecordingItem> next() override;

  /// Line number of the item last returned by next().
  std::int64_t line_number() const { return line_; }

  /// Loads the organized cloud a frame references (its size must match the
  /// header's camera). Throws RecordingError (with the line last read, which
  /// is the frame's when called right after next()) when the frame has no
  /// cloud or the cloud is unreadable.
  features::OrganizedCloud load_cloud(const Frame& frame) const override;

 private:
  [[noreturn]] void fail(const std::string& problem) const;
  RecordingItem parse_line(const std::string& text);

  std::filesystem::path directory_;
  std::filesystem::path file_;
  RecordingReaderOptions options_;
  std::ifstream in_;
  RecordingHeader header_;
  std::int64_t line_ = 0;
  std::optional<double> last_frame_stamp_;
  std::optional<double> last_stamp_;
};

}  // namespace anchoring
