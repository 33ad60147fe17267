#pragma once
// Writing a cairo drawing as a PNG file, the same way as the text outputs
// (pgm/output_file.hpp): through a temporary file and a rename.

#include <filesystem>

#include <cairo.h>

namespace anchoring {

/// Destroys `cr`, writes `surface` to `path` as a PNG and destroys `surface`.
/// On failure `path` is left as it was and std::runtime_error names the file
/// and cairo's reason.
void write_png_atomically(cairo_surface_t* surface, cairo_t* cr, const std::filesystem::path& path);

}  // namespace anchoring
