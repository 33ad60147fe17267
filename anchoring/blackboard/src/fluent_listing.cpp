#include "anchoring/fluent_listing.hpp"

#include "pgm/output_file.hpp"
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

namespace anchoring {

namespace detail {
namespace {

std::string format_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // "n": inf / nan never stored
  return s;
}

bool plain_safe(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '.' || c == '-' ||
                    c == '+' || c == '/';
    if (!ok) return false;
  }
  if (s[0] == '-' && s.size() > 1 && s[1] == '-') return false;
  for (const char* reserved : {"null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE", "yes", "Yes",
                               "no", "No", "on", "On", "off", "Off"}) {
    if (s == reserved) return false;
  }
  return true;
}

std::string format_text(const std::string& s) {
  if (plain_safe(s)) return s;
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default: out += c;
    }
  }
  return out + "\"";
}

std::string format_time(double t) {
  const std::string s = format_number(t);
  return "[" + s + ", " + s + "]";
}

// One fluent's text and the line (1-based) where it starts.
struct Chunk {
  std::string text;
  int first_line = 1;
  int lines = 0;
};

bool is_blank(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto p = line.find_first_not_of(" \t\r");
    if (p != std::string::npos && line[p] != '#') return false;
  }
  return true;
}

std::vector<Chunk> split(const std::string& text) {
  std::vector<Chunk> chunks;
  Chunk current;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  auto flush = [&](int next_first) {
    if (!is_blank(current.text)) chunks.push_back(current);
    current = Chunk{};
    current.first_line = next_first;
  };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const bool separator = line == "---" || line.rfind("--- ", 0) == 0 || line == "...";
    const bool tag = line.rfind("!Fluent", 0) == 0;
    if (separator) {
      flush(number + 1);
      continue;
    }
    if (tag && !is_blank(current.text)) flush(number);
    if (current.text.empty()) current.first_line = number;
    ++current.lines;
    current.text += line;
    current.text += '\n';
  }
  flush(number + 1);
  return chunks;
}

class Parser {
 public:
  Parser(const std::string& source, int first_line) : source_(source), first_line_(first_line) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    const int line = at.Mark().line >= 0 ? first_line_ + at.Mark().line : first_line_;
    throw ListingError(source_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void fail_line(int line, const std::string& what) const {
    throw ListingError(source_ + ":" + std::to_string(line) + ": " + what);
  }

  std::string scalar(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a scalar");
    return n.Scalar();
  }

  double number(const YAML::Node& n, const std::string& what) const {
    std::string s = scalar(n, what);
    const char* b = s.data();
    const char* e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    double v = 0.0;
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) {
      fail(n, what + " must be a finite number, found '" + s + "'");
    }
    return v;
  }

  // A time: t or [t, t].
  double time(const YAML::Node& n, const std::string& what) const {
    if (n.IsScalar()) return number(n, what);
    if (!n.IsSequence() || n.size() != 2) fail(n, what + " must be [t, t] or a number");
    const double a = number(n[0], what);
    const double b = number(n[1], what);
    if (a != b) {
      fail(n, what + " has different bounds [" + format_number(a) + ", " + format_number(b) +
                  "]; only exact times are supported");
    }
    return a;
  }

  Fluent fluent(const YAML::Node& doc) const {
    if (!doc.IsMap()) fail(doc, "a fluent must be a mapping with Class_Instance, StartTime, FinishTime, Properties");
    if (!doc.Tag().empty() && doc.Tag() != "!Fluent" && doc.Tag() != "?") {
      fail(doc, "unexpected tag '" + doc.Tag() + "', expected !Fluent");
    }
    Fluent f;
    bool has_class = false, has_start = false, has_finish = false;
    for (const auto& kv : doc) {
      const std::string key = scalar(kv.first, "a key");
      const YAML::Node& v = kv.second;
      if (key == "Class_Instance") {
        if (!v.IsSequence() || v.size() != 2) fail(v, "Class_Instance must be [Class, instance]");
        f.class_name = scalar(v[0], "the class of Class_Instance");
        f.instance = scalar(v[1], "the instance of Class_Instance");
        if (f.class_name.empty() || f.instance.empty()) fail(v, "Class_Instance has an empty name");
        has_class = true;
      } else if (key == "StartTime") {
        f.start_time = time(v, "StartTime");
        has_start = true;
      } else if (key == "FinishTime") {
        const double t = time(v, "FinishTime");
        if (t != 0.0) f.finish_time = t;
        has_finish = true;
      } else if (key == "Properties") {
        if (v.IsNull()) continue;
        if (!v.IsSequence()) fail(v, "Properties must be a list of [name, type, value]");
        for (const auto& p : v) {
          if (!p.IsSequence() || p.size() != 3) fail(p, "a property must be [name, type, value]");
          FluentProperty prop;
          prop.name = scalar(p[0], "a property name");
          prop.type = scalar(p[1], "a property type");
          if (prop.name.empty() || prop.type.empty()) fail(p, "a property has an empty name or type");
          if (is_numeric_type(prop.type)) {
            prop.value = number(p[2], "property " + prop.name + " (" + prop.type + ")");
          } else {
            prop.value = scalar(p[2], "property " + prop.name);
          }
          f.properties.push_back(std::move(prop));
        }
      } else {
        fail(kv.first, "unknown key '" + key + "' (expected Class_Instance, StartTime, FinishTime, Properties)");
      }
    }
    if (!has_class) fail(doc, "fluent without Class_Instance");
    if (!has_start) fail(doc, "fluent " + f.instance + " without StartTime");
    if (!has_finish) fail(doc, "fluent " + f.instance + " without FinishTime");
    if (f.finish_time && *f.finish_time < f.start_time) {
      fail(doc, "fluent " + f.instance + " finishes (" + format_number(*f.finish_time) + ") before it starts (" +
                    format_number(f.start_time) + ")");
    }
    return f;
  }

 private:
  std::string source_;
  int first_line_;
};

}  // namespace
}  // namespace detail

void write_listing(std::ostream& out, const std::vector<Fluent>& fluents) {
  using detail::format_number;
  using detail::format_text;
  bool first = true;
  for (const auto& f : fluents) {
    if (!first) out << "---\n";
    first = false;
    out << "!Fluent\n";
    out << "Class_Instance: [" << format_text(f.class_name) << ", " << format_text(f.instance) << "]\n";
    out << "StartTime: " << detail::format_time(f.start_time) << '\n';
    out << "FinishTime: " << detail::format_time(f.finish_time.value_or(0.0)) << '\n';
    if (f.properties.empty()) {
      out << "Properties: []\n";
      continue;
    }
    out << "Properties:\n";
    for (const auto& p : f.properties) {
      out << "  - [" << format_text(p.name) << ", " << format_text(p.type) << ", "
          << (p.is_number() ? format_number(p.number()) : format_text(p.text())) << "]\n";
    }
  }
}

std::string to_listing(const std::vector<Fluent>& fluents) {
  std::ostringstream out;
  write_listing(out, fluents);
  return out.str();
}

void save_listing(const std::string& path, const std::vector<Fluent>& fluents) {
  try {
    pgm::write_output_file(path, [&](std::ostream& out) { write_listing(out, fluents); });
  } catch (const pgm::OutputError& e) {
    throw BlackboardError(e.what());
  }
}

std::vector<Fluent> parse_listing(const std::string& text, const std::string& source) {
  std::vector<Fluent> out;
  for (const auto& chunk : detail::split(text)) {
    const detail::Parser parser(source, chunk.first_line);
    // yaml-cpp reports an unterminated construct at the end of the input:
    // name the chunk's last line instead.
    auto line_of = [&chunk](const YAML::Mark& mark) {
      return chunk.first_line + std::clamp(mark.line, 0, std::max(0, chunk.lines - 1));
    };
    YAML::Node doc;
    try {
      doc = YAML::Load(chunk.text);
    } catch (const YAML::Exception& e) {
      parser.fail_line(line_of(e.mark), "invalid YAML: " + e.msg);
    }
    try {
      out.push_back(parser.fluent(doc));
    } catch (const YAML::Exception& e) {
      parser.fail_line(line_of(e.mark), "malformed fluent: " + e.msg);
    }
  }
  return out;
}

std::vector<Fluent> load_listing(const std::string& path) {
  // A directory opens like a file on POSIX and then reads as empty: an
  // empty listing, zero fluents.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ListingError(path + ": is a directory, not a fluent listing");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ListingError(path + ": cannot read listing");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ListingError(path + ": cannot read listing");
  return parse_listing(text.str(), path);
}

}  // namespace anchoring
