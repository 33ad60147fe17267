#include "anchoring/png_file.hpp"

#include <stdexcept>
#include <string>

#include <cairo.h>

#include "pgm/output_file.hpp"

namespace anchoring {

void write_png_atomically(cairo_surface_t* surface, cairo_t* cr, const std::filesystem::path& path) {
  cairo_destroy(cr);
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  try {
    pgm::OutputFile out(path);
    status = cairo_surface_write_to_png(surface, out.path_for_writing().c_str());
    cairo_surface_destroy(surface);
    surface = nullptr;
    if (status != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error(path.string() + ": cannot write PNG (" + cairo_status_to_string(status) + ")");
    }
    out.commit();
  } catch (...) {
    if (surface != nullptr) cairo_surface_destroy(surface);
    throw;
  }
}

}  // namespace anchoring
