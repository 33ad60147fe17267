#include "anchoring/evaluation_figures.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <cairo.h>

#include "anchoring/png_file.hpp"

namespace anchoring {

void write_confusion_png(const std::vector<std::string>& categories, const std::vector<std::vector<int>>& confusion,
                         const std::string& title, const std::filesystem::path& path) {
  const int k = static_cast<int>(categories.size());
  assert(confusion.size() == categories.size());
  const int cell = 56, left = 110, top = 60;
  const int w = left + k * cell + 20, h = top + k * cell + 80;
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  cairo_t* cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 13);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, 10, 22);
  cairo_show_text(cr, title.c_str());
  cairo_set_font_size(cr, 11);
  for (int i = 0; i < k; ++i) {
    const auto& counts = confusion[static_cast<std::size_t>(i)];
    assert(counts.size() == categories.size());
    int row = 0;
    for (int j = 0; j < k; ++j) row += counts[static_cast<std::size_t>(j)];
    for (int j = 0; j < k; ++j) {
      const int c = counts[static_cast<std::size_t>(j)];
      const double f = row > 0 ? static_cast<double>(c) / row : 0.0;
      cairo_rectangle(cr, left + j * cell, top + i * cell, cell, cell);
      cairo_set_source_rgb(cr, 1 - 0.8 * f, 1 - 0.6 * f, 1);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
      cairo_set_line_width(cr, 1);
      cairo_stroke(cr);
      char text[32];
      std::snprintf(text, sizeof text, "%d", c);
      cairo_set_source_rgb(cr, f > 0.6 ? 1 : 0, f > 0.6 ? 1 : 0, f > 0.6 ? 1 : 0);
      cairo_move_to(cr, left + j * cell + cell / 2 - 8, top + i * cell + cell / 2 + 4);
      cairo_show_text(cr, text);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, 8, top + i * cell + cell / 2 + 4);
    cairo_show_text(cr, categories[static_cast<std::size_t>(i)].c_str());
    cairo_save(cr);
    cairo_translate(cr, left + i * cell + cell / 2 + 4, top + k * cell + 75);
    cairo_rotate(cr, -std::numbers::pi / 2);
    cairo_move_to(cr, 0, 0);
    cairo_show_text(cr, categories[static_cast<std::size_t>(i)].c_str());
    cairo_restore(cr);
  }
  cairo_move_to(cr, 8, top - 8);
  cairo_show_text(cr, "truth \\ predicted");
  write_png_atomically(s, cr, path);
}

void write_similarity_png(const std::vector<std::array<double, 3>>& samples, const SimilarityModel& boundary,
                          const std::filesystem::path& path) {
  const int w = 640, h = 480, left = 60, bottom = 50, right = 20, top = 40;
  double xmax = 0.0, ymax = 0.0;
  for (const auto& p : samples) {
    xmax = std::max(xmax, p[0]);
    ymax = std::max(ymax, p[1]);
  }
  xmax = xmax > 0 ? xmax * 1.05 : 1.0;
  ymax = ymax > 0 ? ymax * 1.05 : 1.0;
  auto X = [&](double x) { return left + x / xmax * (w - left - right); };
  auto Y = [&](double y) { return h - bottom - y / ymax * (h - top - bottom); };
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  cairo_t* cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  for (int pass = 0; pass < 2; ++pass) {  // different first, same on top
    for (const auto& p : samples) {
      const bool same = p[2] > 0.5;
      if (same != (pass == 1)) continue;
      cairo_arc(cr, X(p[0]), Y(p[1]), 2.5, 0, 2 * std::numbers::pi);
      if (same)
        cairo_set_source_rgba(cr, 0.1, 0.6, 0.1, 0.8);
      else
        cairo_set_source_rgba(cr, 0.85, 0.2, 0.2, 0.5);
      cairo_fill(cr);
    }
  }
  // Boundary: n0 (x - m0)/s0 + n1 (y - m1)/s1 + b = 0.
  const auto& m = boundary;
  if (m.trained() && m.num_features() == 2) {
    const double n0 = m.normal()[0] / m.scale()[0], n1 = m.normal()[1] / m.scale()[1];
    const double c = m.offset() - n0 * m.mean()[0] - n1 * m.mean()[1];
    cairo_save(cr);
    cairo_rectangle(cr, left, top, w - left - right, h - top - bottom);
    cairo_clip(cr);
    cairo_set_source_rgb(cr, 0, 0, 0.8);
    cairo_set_line_width(cr, 2);
    if (std::abs(n1) > 1e-12) {
      cairo_move_to(cr, X(0), Y(-c / n1));
      cairo_line_to(cr, X(xmax), Y(-(c + n0 * xmax) / n1));
    } else if (std::abs(n0) > 1e-12) {
      cairo_move_to(cr, X(-c / n0), Y(0));
      cairo_line_to(cr, X(-c / n0), Y(ymax));
    }
    cairo_stroke(cr);
    cairo_restore(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, left, top, w - left - right, h - top - bottom);
  cairo_stroke(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  char text[128];
  std::snprintf(text, sizeof text, "distance (m), 0 .. %.2f", xmax);
  cairo_move_to(cr, w / 2 - 60, h - 15);
  cairo_show_text(cr, text);
  cairo_save(cr);
  std::snprintf(text, sizeof text, "diff_object_types_norm, 0 .. %.2f", ymax);
  cairo_translate(cr, 20, h / 2 + 90);
  cairo_rotate(cr, -std::numbers::pi / 2);
  cairo_move_to(cr, 0, 0);
  cairo_show_text(cr, text);
  cairo_restore(cr);
  cairo_move_to(cr, left, 25);
  cairo_show_text(cr, "green: same object, red: different object, blue: SVM boundary (set a)");
  write_png_atomically(s, cr, path);
}

}  // namespace anchoring
