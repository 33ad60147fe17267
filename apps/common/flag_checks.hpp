#pragma once
// Validators for numeric command-line flags shared by the programs. CLI11's
// own range checks let NaN through (every comparison with NaN is false), so a
// flag given "nan" would silently act like an unset one; these reject it.
// A failed check is a CLI11 ValidationError: "--flag: <what is wrong>".

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace flag_checks {

/// `v` as a flag takes it, in the shortest form that reads back to it
/// ("0.001", "1").
inline std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// The value of `text` when it is a finite number (no nan, inf or overflow).
inline std::optional<double> finite_value(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

/// A finite number.
inline CLI::Validator finite() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!finite_value(text)) return "expected a finite number, found '" + text + "'";
        return {};
      },
      "FINITE");
}

/// A finite number >= 0.
inline CLI::Validator finite_non_negative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const auto v = finite_value(text);
        if (!v || *v < 0.0) return "expected a finite number >= 0, found '" + text + "'";
        return {};
      },
      "FINITE >= 0");
}

/// "auto", or a finite number >= 0 (an L2 strength that may be selected).
inline CLI::Validator auto_or_finite_non_negative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text == "auto") return {};
        const auto v = finite_value(text);
        if (!v || *v < 0.0) return "expected auto or a finite number >= 0, found '" + text + "'";
        return {};
      },
      "auto|NUMBER");
}

}  // namespace flag_checks
