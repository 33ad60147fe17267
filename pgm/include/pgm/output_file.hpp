#pragma once
// The one way every program and library writer of this project writes an
// output file, so that a reader never sees it half-written and a failed write
// never destroys what was there:
//
// - a regular file (or a path that does not exist yet) is written to a
//   temporary sibling ".NAME.partial-PID" and renamed over NAME on commit();
//   an OutputFile destroyed without commit() removes its temporary file;
// - a symbolic link is resolved, and its final target is written (the link
//   itself stays a link);
// - anything else that exists (a device such as /dev/null or /dev/full, a
//   FIFO) is written directly, since it cannot be replaced by a rename;
// - "-" is the standard output.
//
// Temporaries left by a process that was killed are recognised by their name:
// remove_stale_temporaries() removes those whose writer no longer runs; the
// programs call it on their output directories before they write.

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iosfwd>
#include <span>
#include <string>

#include "pgm/format_error.hpp"

namespace pgm {

/// An output that cannot be opened, written or moved into place, or that is
/// one of the program's inputs. Names the file; line() is 0.
class OutputError : public FormatError {
 public:
  OutputError(const std::filesystem::path& path, const std::string& problem) : FormatError(path.string(), 0, problem) {}
};

class OutputFile {
 public:
  /// Opens `path` for writing as described above. Throws OutputError when the
  /// path is a directory, its symbolic links loop, or it cannot be opened.
  explicit OutputFile(const std::filesystem::path& path);
  /// Without commit(): the temporary file is removed and the target is left
  /// as it was.
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// The stream to write to.
  std::ostream& stream();

  /// For writers that take a file name instead of a stream (cairo, PCL): the
  /// path they should write, the temporary file or the target itself when it
  /// is written in place. The stream is closed first and must not be used
  /// afterwards. Not available for the standard output.
  const std::filesystem::path& path_for_writing();

  /// Flushes, checks that every byte was written and moves the temporary file
  /// over the target. Throws OutputError (and removes the temporary file) on
  /// failure; the target is then unchanged.
  void commit();

  /// The path as given.
  const std::filesystem::path& path() const { return path_; }
  /// The file that is written: `path` with its symbolic links resolved.
  const std::filesystem::path& target() const { return target_; }
  /// True when the target is written directly (a device, a FIFO, stdout).
  bool in_place() const { return in_place_; }

 private:
  void discard() noexcept;

  std::filesystem::path path_;
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::ofstream file_;
  bool to_stdout_ = false;
  bool in_place_ = false;
  bool closed_for_name_ = false;
  bool done_ = false;
};

/// Writes `path` by calling `body` on an OutputFile's stream, then commits.
/// If `body` throws, the target is left as it was and the exception passes on.
void write_output_file(const std::filesystem::path& path, const std::function<void(std::ostream&)>& body);

/// Refuses, before any work is done, an output that is one of the inputs:
/// throws OutputError naming `output` when it is the same file as an entry of
/// `inputs`, by device and inode when both exist (so links and other
/// spellings are caught), otherwise by their absolute, normalised paths.
/// When an input is a directory, an output inside it that the program would
/// read as part of that input is the caller's to check (give the files).
void ensure_not_an_input(const std::filesystem::path& output, std::span<const std::filesystem::path> inputs);
void ensure_not_an_input(const std::filesystem::path& output, std::initializer_list<std::filesystem::path> inputs);

/// The temporary name OutputFile uses for `target` in this process.
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

/// True when `name` (a file name without directory) is a temporary of
/// OutputFile for some target.
bool is_temporary_name(const std::string& name);

/// Removes the temporaries in `directory` whose writing process no longer
/// runs (killed before it could commit or clean up). Returns how many were
/// removed. Errors (an unreadable directory) are ignored: this is tidying.
std::size_t remove_stale_temporaries(const std::filesystem::path& directory);

}  // namespace pgm
