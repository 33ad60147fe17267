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

}  // namespace anchoring
