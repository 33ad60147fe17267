#include "pgm/output_file.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <iostream>
#include <string_view>
#include <system_error>

#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

namespace pgm {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kPartial = ".partial-";
constexpr int kMaxLinks = 40;  // as the kernel's ELOOP limit

// `path` with every symbolic link of its last component followed, dangling
// links included (their target is created).
fs::path resolve_links(const fs::path& path) {
  fs::path p = path;
  for (int i = 0; i < kMaxLinks; ++i) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p;
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) throw OutputError(path, "cannot read the symbolic link: " + ec.message());
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  throw OutputError(path, "too many levels of symbolic links");
}

bool process_is_running(long pid) {
  if (pid <= 0) return true;  // not a name we made: leave it
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH;
}

}  // namespace

fs::path temporary_path_for(const fs::path& target) {
  fs::path t = target.parent_path();
  t /= "." + target.filename().string() + std::string(kPartial) + std::to_string(::getpid());
  return t;
}

bool is_temporary_name(const std::string& name) {
  if (name.size() < 2 || name.front() != '.') return false;
  const std::size_t at = name.rfind(kPartial);
  if (at == std::string::npos || at < 2) return false;
  const std::size_t digits = at + kPartial.size();
  if (digits >= name.size()) return false;
  for (std::size_t i = digits; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
  }
  return true;
}

std::size_t remove_stale_temporaries(const fs::path& directory) {
  std::size_t removed = 0;
  std::error_code ec;
  fs::directory_iterator it(directory.empty() ? fs::path(".") : directory, ec);
  if (ec) return 0;
  for (const auto& entry : it) {
    const std::string name = entry.path().filename().string();
    if (!is_temporary_name(name)) continue;
    std::error_code sec;
    if (!entry.is_regular_file(sec)) continue;
    const std::string digits = name.substr(name.rfind(kPartial) + kPartial.size());
    if (digits.size() > 9) continue;
    if (process_is_running(std::stol(digits))) continue;
    if (fs::remove(entry.path(), sec)) ++removed;
  }
  return removed;
}

OutputFile::OutputFile(const fs::path& path) : path_(path) {
  if (path_.empty()) throw OutputError(path_, "empty output path");
  if (path_ == "-") {
    to_stdout_ = true;
    in_place_ = true;
    target_ = path_;
    return;
  }
  target_ = resolve_links(path_);
  std::error_code ec;
  const fs::file_status st = fs::status(target_, ec);
  if (fs::is_directory(st)) throw OutputError(path_, "is a directory, expected a file");
  in_place_ = fs::exists(st) && !fs::is_regular_file(st);
  if (in_place_) {
    file_.open(target_, std::ios::binary | std::ios::out);
    if (!file_) throw OutputError(path_, std::string("cannot open for writing: ") + std::strerror(errno));
    return;
  }
  temporary_ = temporary_path_for(target_);
  file_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!file_) {
    const int err = errno;
    std::error_code ignored;
    fs::remove(temporary_, ignored);
    throw OutputError(path_, std::string("cannot open for writing: ") + std::strerror(err));
  }
}

OutputFile::~OutputFile() {
  if (!done_) discard();
}

void OutputFile::discard() noexcept {
  done_ = true;
  if (file_.is_open()) file_.close();
  if (!temporary_.empty()) {
    std::error_code ignored;
    fs::remove(temporary_, ignored);
  }
}

std::ostream& OutputFile::stream() {
  if (to_stdout_) return std::cout;
  return file_;
}

const fs::path& OutputFile::path_for_writing() {
  if (to_stdout_) throw OutputError(path_, "this output cannot be written to the standard output");
  if (file_.is_open()) file_.close();
  closed_for_name_ = true;
  return in_place_ ? target_ : temporary_;
}

void OutputFile::commit() {
  if (done_) throw OutputError(path_, "already committed");
  if (to_stdout_) {
    std::cout.flush();
    done_ = true;
    if (!std::cout) throw OutputError(path_, "write error on the standard output");
    return;
  }
  if (!closed_for_name_) {
    file_.flush();
    const bool ok = static_cast<bool>(file_);
    const int err = errno;
    file_.close();
    if (!ok || file_.fail()) {
      discard();
      throw OutputError(path_, std::string("write error: ") + (err != 0 ? std::strerror(err) : "stream failed"));
    }
  }
  if (in_place_) {
    done_ = true;
    return;
  }
  std::error_code ec;
  fs::rename(temporary_, target_, ec);
  if (ec) {
    discard();
    throw OutputError(path_, "cannot move the written file into place: " + ec.message());
  }
  done_ = true;
}

void write_output_file(const fs::path& path, const std::function<void(std::ostream&)>& body) {
  OutputFile out(path);
  body(out.stream());
  out.commit();
}

namespace {

fs::path normalised(const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) abs = fs::absolute(p, ec).lexically_normal();
  return abs;
}

}  // namespace

void ensure_not_an_input(const fs::path& output, std::span<const fs::path> inputs) {
  if (output.empty() || output == "-") return;
  struct ::stat out_stat {};
  const bool out_exists = ::stat(output.c_str(), &out_stat) == 0;
  const fs::path out_norm = normalised(output);
  for (const auto& input : inputs) {
    if (input.empty() || input == "-") continue;
    struct ::stat in_stat {};
    bool same = false;
    if (out_exists && ::stat(input.c_str(), &in_stat) == 0) {
      same = in_stat.st_dev == out_stat.st_dev && in_stat.st_ino == out_stat.st_ino;
      // A device or FIFO written in place destroys nothing.
      if (same && !S_ISREG(out_stat.st_mode) && !S_ISDIR(out_stat.st_mode)) same = false;
    } else {
      same = normalised(input) == out_norm;
    }
    if (same) {
      throw OutputError(output, "is also an input ('" + input.string() + "'); writing it would destroy the input");
    }
  }
}

void ensure_not_an_input(const fs::path& output, std::initializer_list<fs::path> inputs) {
  ensure_not_an_input(output, std::span<const fs::path>(inputs.begin(), inputs.size()));
}

}  // namespace pgm
