#pragma once
// The --json FILE|- output of both programs (docs/json-output.md): a JSON
// object whose first keys are "format" (what the document is, e.g.
// "pgm-infer-summary") and "version" (its schema version, an integer raised
// when a key changes meaning or goes away), written through pgm::OutputFile:
// a file is written to a temporary sibling and renamed into place, so a
// reader never sees half a document; "-" is the standard output.

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "pgm/output_file.hpp"

namespace json_output {

/// An object with "format" and "version" as its first keys.
inline nlohmann::ordered_json document(const std::string& format, int version) {
  nlohmann::ordered_json doc = nlohmann::ordered_json::object();
  doc["format"] = format;
  doc["version"] = version;
  return doc;
}

/// `body`'s keys after "format" and "version" (a "format" or "version" key of
/// `body` is replaced by the given ones).
inline nlohmann::ordered_json document(const std::string& format, int version, const nlohmann::ordered_json& body) {
  nlohmann::ordered_json doc = document(format, version);
  for (const auto& [key, value] : body.items()) {
    if (key != "format" && key != "version") doc[key] = value;
  }
  return doc;
}

/// The text written for `doc`: indented by 2, a final newline; names that
/// come from files and are not valid UTF-8 get replacement characters rather
/// than failing after the work is done.
inline std::string text(const nlohmann::ordered_json& doc) {
  return doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + '\n';
}

/// Writes `doc` to `path` ("-": stdout) through pgm::OutputFile. Throws
/// pgm::OutputError when it cannot be written (the target is then unchanged).
inline void write(const std::string& path, const nlohmann::ordered_json& doc) {
  pgm::OutputFile out(path);
  out.stream() << text(doc);
  out.commit();
}

/// write(path, document(format, version, body)).
inline void write(const std::string& path, const std::string& format, int version, const nlohmann::ordered_json& body) {
  write(path, document(format, version, body));
}

}  // namespace json_output
