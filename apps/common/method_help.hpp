#pragma once
// Help text of the inference-method flags of both programs, derived from the
// method registry (pgm/methods.hpp): the method names, and per method its
// options with their values and defaults. No default is written here.

#include <string>
#include <vector>

#include "pgm/methods.hpp"

namespace method_help {

/// The registry's methods that `wanted` accepts, comma-separated.
template <class Wanted>
std::string names(Wanted wanted) {
  std::string s;
  for (const pgm::MethodInfo& m : pgm::method_infos()) {
    if (wanted(m.capabilities)) s += (s.empty() ? "" : ", ") + m.name;
  }
  return s;
}

inline std::string all_names() {
  return names([](const pgm::MethodCapabilities&) { return true; });
}
inline std::string map_names() {
  return names([](const pgm::MethodCapabilities& c) { return c.map; });
}

/// A help footer: one block per method that `wanted` accepts, its name and
/// summary, then one line per option: "key=VALUES (default D): help".
template <class Wanted>
std::string options_footer(const std::string& title, Wanted wanted) {
  std::string s = title + "\n";
  for (const pgm::MethodInfo& m : pgm::method_infos()) {
    if (!wanted(m.capabilities)) continue;
    s += "  " + m.name + ": " + m.summary + "\n";
    if (m.options.empty()) s += "      (no options)\n";
    for (const pgm::OptionInfo& o : m.options) {
      std::string values;
      if (o.kind == pgm::OptionKind::kChoice) {
        for (const std::string& c : o.choices) values += (values.empty() ? "" : "|") + c;
      } else {
        values = pgm::to_string(o.kind);
      }
      s += "      " + o.name + "=" + values + " (default " + o.default_value + "): " + o.help + "\n";
    }
  }
  return s;
}

/// `KEY=VALUE` items as parameters (a key given again: the last value);
/// throws `Error` (constructed from a message) naming `flag` for an item
/// without '='.
template <class Error>
pgm::MethodParams parse_params(const std::vector<std::string>& items, const std::string& flag) {
  pgm::MethodParams params;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw Error(flag + " '" + item + "': expected key=value");
    params[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return params;
}

}  // namespace method_help
