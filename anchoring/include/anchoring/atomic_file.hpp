#pragma once
// Writing an output file so that a reader never sees it half-written and an
// earlier version survives a failed write.

#include <filesystem>
#include <string>

namespace anchoring {

/// Writes `text` to a temporary file beside `path` and renames it over `path`.
/// On failure the temporary file is removed, `path` is left as it was, and
/// std::runtime_error is thrown with a message naming the file.
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

/// The last step of such a write: renames the written `tmp` over `path`; on
/// failure removes `tmp` and throws std::runtime_error naming `path`.
void move_into_place(const std::filesystem::path& tmp, const std::filesystem::path& path);

}  // namespace anchoring
