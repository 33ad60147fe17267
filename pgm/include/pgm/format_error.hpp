#pragma once
// The exception every model, evidence and solution file reader and writer of
// pgm throws on bad input: it names the file, the line (1-based; 0 when the
// problem is not tied to a line, e.g. a file that cannot be opened) and what
// was expected. what() reads "model.uai:12: expected 4 table entries, found 3".

#include <cstddef>
#include <stdexcept>
#include <string>

namespace pgm {

class FormatError : public std::runtime_error {
 public:
  FormatError(std::string file, std::size_t line, const std::string& problem)
      : std::runtime_error(compose(file, line, problem)), file_(std::move(file)), line_(line), problem_(problem) {}

  /// The file as the caller named it.
  const std::string& file() const { return file_; }
  /// 1-based line of the offending token; 0 when no line applies.
  std::size_t line() const { return line_; }
  /// The message without the "file:line: " prefix.
  const std::string& problem() const { return problem_; }

 private:
  static std::string compose(const std::string& file, std::size_t line, const std::string& problem) {
    return line > 0 ? file + ":" + std::to_string(line) + ": " + problem : file + ": " + problem;
  }

  std::string file_;
  std::size_t line_;
  std::string problem_;
};

}  // namespace pgm
