#include "anchoring/png_file.hpp"

#include "anchoring/atomic_file.hpp"

#include <stdexcept>
#include <string>
#include <system_error>

namespace anchoring {

void write_png_atomically(cairo_surface_t* surface, cairo_t* cr, const std::filesystem::path& path) {
  cairo_destroy(cr);
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  const cairo_status_t status = cairo_surface_write_to_png(surface, tmp.c_str());
  cairo_surface_destroy(surface);
  std::error_code ec;
  if (status != CAIRO_STATUS_SUCCESS) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot write PNG (" + cairo_status_to_string(status) + ")");
  }
  move_into_place(tmp, path);
}

}  // namespace anchoring
