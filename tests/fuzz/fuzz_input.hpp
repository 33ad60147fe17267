#pragma once
// Shared by the harnesses of tests/fuzz: the bytes of one input as text or
// as a file for the readers that take only paths.
//
// Every harness defines LLVMFuzzerTestOneInput, which feeds the bytes to one
// reader and catches exactly the exceptions that reader documents for bad
// input. Anything else escaping (another exception type, a crash, a
// sanitizer report) is a bug: libFuzzer reports it, and replay_main.cpp
// fails on it.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace fuzz {

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// A directory of this process for input files, created on first use.
inline std::filesystem::path scratch_directory() {
  const auto dir = std::filesystem::temp_directory_path() / ("ca-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes the bytes to `path` (replacing it).
inline void write_file(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace fuzz
