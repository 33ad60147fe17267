#include "anchoring/bag/conventions.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

#include <nlohmann/json.hpp>

#include "anchoring/bag/bag_export.hpp"
#include "pgm/enum_names.hpp"

namespace anchoring::bag {

using ordered_json = nlohmann::ordered_json;

namespace {

constexpr pgm::EnumName<BagCompression> kBagCompressionNames[] = {
    {BagCompression::kNone, "none"}, {BagCompression::kBz2, "bz2"}, {BagCompression::kLz4, "lz4"}};

// "unknown bag compression 'x' (none, bz2, lz4)".
constexpr pgm::NameMessage kBagCompressionMessage{"unknown {what} '{text}' ({names})", "", ", "};

}  // namespace

BagCompression parse_bag_compression(const std::string& name) {
  return pgm::parse_name<std::invalid_argument>(kBagCompressionNames, name, "bag compression", kBagCompressionMessage);
}

std::string without_rosbag_message() {
  return "built without ROS bag support (configure with -DCA_WITH_ROSBAG=ON after installing librosbag-dev, "
         "libsensor-msgs-dev, libgeometry-msgs-dev, libvisualization-msgs-dev and libtf2-msgs-dev: scripts/setup.sh)";
}

std::string format_confidences(const std::vector<std::string>& categories, const std::vector<double>& confidences) {
  ordered_json j = ordered_json::object();
  for (std::size_t i = 0; i < categories.size() && i < confidences.size(); ++i) j[categories[i]] = confidences[i];
  return j.dump();
}

namespace {

// "'name'" (built in steps: GCC 12 warns falsely on "'" + name + "'").
std::string in_quotes(const std::string& name) {
  std::string q;
  q.reserve(name.size() + 2);
  q += '\'';
  q += name;
  q += '\'';
  return q;
}

double checked_value(double v, const std::string& what) {
  if (!std::isfinite(v)) throw std::invalid_argument("non-finite confidence for " + what);
  if (v < 0) throw std::invalid_argument("negative confidence " + std::to_string(v) + " for " + what);
  return v;
}

double json_number(const ordered_json& v, const std::string& what) {
  if (!v.is_number()) throw std::invalid_argument("confidence for " + what + " is not a number: " + v.dump());
  return checked_value(v.get<double>(), what);
}

void add_named(ConfidenceText& out, std::string name, double value) {
  if (name.empty()) throw std::invalid_argument("an empty category name");
  for (const auto& [n, v] : out.named) {
    if (n == name) throw std::invalid_argument("category '" + name + "' given twice");
  }
  out.named.emplace_back(std::move(name), value);
}

const ordered_json* find_key(const ordered_json& o, std::initializer_list<const char*> keys) {
  for (const char* k : keys) {
    if (auto it = o.find(k); it != o.end()) return &*it;
  }
  return nullptr;
}

ConfidenceText from_json(const ordered_json& j, int depth) {
  ConfidenceText out;
  if (j.is_object()) {
    if (j.size() == 1 && depth == 0) {
      const auto& [key, value] = *j.items().begin();
      if ((key == "confidences" || key == "scores" || key == "probabilities") &&
          (value.is_object() || value.is_array())) {
        return from_json(value, depth + 1);
      }
    }
    for (const auto& [key, value] : j.items()) add_named(out, key, json_number(value, in_quotes(key)));
    return out;
  }
  if (j.is_array()) {
    const bool all_numbers = std::all_of(j.begin(), j.end(), [](const ordered_json& v) { return v.is_number(); });
    if (all_numbers) {
      std::vector<double> list;
      for (std::size_t i = 0; i < j.size(); ++i) list.push_back(json_number(j[i], "entry " + std::to_string(i)));
      out.list = std::move(list);
      return out;
    }
    for (std::size_t i = 0; i < j.size(); ++i) {
      const auto& e = j[i];
      if (e.is_array() && e.size() == 2 && e[0].is_string()) {
        add_named(out, e[0].get<std::string>(), json_number(e[1], in_quotes(e[0].get<std::string>())));
      } else if (e.is_object()) {
        const auto* name = find_key(e, {"label", "category", "class", "name"});
        const auto* value = find_key(e, {"score", "confidence", "probability", "p"});
        if (!name || !name->is_string() || !value) {
          throw std::invalid_argument("entry " + std::to_string(i) + " has no label and score: " + e.dump());
        }
        add_named(out, name->get<std::string>(), json_number(*value, in_quotes(name->get<std::string>())));
      } else {
        throw std::invalid_argument("entry " + std::to_string(i) +
                                    " is neither a number, a [name, value] pair "
                                    "nor an object with label and score: " +
                                    e.dump());
      }
    }
    return out;
  }
  throw std::invalid_argument("expected a JSON object or list, found " + j.dump());
}

bool is_separator(char c) { return c == ',' || c == ';' || std::isspace(static_cast<unsigned char>(c)); }

}  // namespace

ConfidenceText parse_confidence_text(std::string_view text) {
  std::size_t b = 0, e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  const std::string_view t = text.substr(b, e - b);
  if (t.empty()) throw std::invalid_argument("empty text (expected the confidences, e.g. {\"mug\": 0.8})");
  if (t.front() == '{' || t.front() == '[') {
    ordered_json j;
    try {
      j = ordered_json::parse(t);
    } catch (const nlohmann::json::exception& ex) {
      throw std::invalid_argument(std::string("bad JSON: ") + ex.what());
    }
    return from_json(j, 0);
  }
  // name: value pairs, or a single name.
  ConfidenceText out;
  std::size_t i = 0;
  const auto skip = [&] {
    while (i < t.size() && is_separator(t[i])) ++i;
  };
  const bool has_delimiter = t.find(':') != std::string_view::npos || t.find('=') != std::string_view::npos;
  if (!has_delimiter) {
    bool single = true;
    for (char c : t) single = single && !is_separator(c);
    if (!single) throw std::invalid_argument("expected name: value pairs, found '" + std::string(t) + "'");
    add_named(out, std::string(t), 1.0);
    return out;
  }
  skip();
  while (i < t.size()) {
    const std::size_t name_start = i;
    while (i < t.size() && t[i] != ':' && t[i] != '=' && !is_separator(t[i])) ++i;
    std::string name(t.substr(name_start, i - name_start));
    while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i]))) ++i;
    if (i >= t.size() || (t[i] != ':' && t[i] != '=')) {
      throw std::invalid_argument(in_quotes(name) + " has no value (expected name: value)");
    }
    ++i;
    while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i]))) ++i;
    const std::size_t value_start = i;
    while (i < t.size() && !is_separator(t[i])) ++i;
    const std::string_view value_text = t.substr(value_start, i - value_start);
    double v = 0;
    const auto r = std::from_chars(value_text.data(), value_text.data() + value_text.size(), v);
    if (value_text.empty() || r.ec != std::errc() || r.ptr != value_text.data() + value_text.size()) {
      throw std::invalid_argument("value of '" + name + "' is not a number: '" + std::string(value_text) + "'");
    }
    const double checked = checked_value(v, in_quotes(name));
    add_named(out, std::move(name), checked);
    skip();
  }
  return out;
}

std::vector<double> confidence_vector(const ConfidenceText& text, const std::vector<std::string>& categories) {
  if (text.list) {
    if (text.list->size() != categories.size()) {
      throw std::invalid_argument("a list of " + std::to_string(text.list->size()) + " confidences for " +
                                  std::to_string(categories.size()) + " categories");
    }
    return *text.list;
  }
  std::vector<double> out(categories.size(), 0.0);
  for (const auto& [name, value] : text.named) {
    const auto it = std::find(categories.begin(), categories.end(), name);
    if (it == categories.end()) throw std::invalid_argument("unknown category '" + name + "'");
    out[static_cast<std::size_t>(it - categories.begin())] = value;
  }
  return out;
}

long long to_nanoseconds(double seconds) { return std::llround(seconds * 1e9); }
double to_seconds(long long nanoseconds) { return static_cast<double>(nanoseconds) / 1e9; }
std::string format_stamp(long long ns) {
  char buf[48];
  const long long sec = ns >= 0 ? ns / 1000000000 : -((-ns + 999999999) / 1000000000);
  const long long frac = ns - sec * 1000000000;
  std::snprintf(buf, sizeof buf, "%lld.%09lld", sec, frac);
  return buf;
}

}  // namespace anchoring::bag
