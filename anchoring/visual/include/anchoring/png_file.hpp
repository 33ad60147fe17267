#pragma once
// Writing a cairo drawing as a PNG file, the same way as the text outputs
// (pgm/output_file.hpp): through a temporary file and a rename.
//
// The header does not include <cairo.h>: cairo's two handle types are
// declared here as the opaque structs cairo.h declares them, so a user that
// never draws does not need cairo's headers. A user that draws includes
// <cairo.h> itself (and links cairo).

#include <filesystem>

extern "C" {
typedef struct _cairo cairo_t;
typedef struct _cairo_surface cairo_surface_t;
}

namespace anchoring {

/// Destroys `cr`, writes `surface` to `path` as a PNG and destroys `surface`.
/// On failure `path` is left as it was and std::runtime_error names the file
/// and cairo's reason.
void write_png_atomically(cairo_surface_t* surface, cairo_t* cr, const std::filesystem::path& path);

}  // namespace anchoring
