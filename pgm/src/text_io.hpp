#pragma once
// Private helpers of the file formats: a whitespace tokenizer that tracks line
// numbers for error messages and strict number parsing. Files are written
// through pgm/output_file.hpp.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pgm/format_error.hpp"

namespace pgm::detail {

class TokenReader {
 public:
  /// Reads all of `in`; `file` names it in messages. When `comment` is not
  /// '\0', a token starting with it begins a comment running to the end of
  /// the line.
  TokenReader(std::istream& in, std::string file, char comment = '\0');

  /// Reads the whole file at `path`; throws FormatError when it cannot be read.
  static TokenReader from_file(const std::filesystem::path& path, char comment = '\0');
  /// Reads `text`; `file` names it in messages.
  TokenReader(std::string text, std::string file, char comment);

  /// True when only whitespace and comments remain.
  bool at_end();
  /// The next token; throws "unexpected end of file, expected <what>".
  std::string_view next(std::string_view what);
  /// The next token as an integer in [min, max].
  std::int64_t next_int(std::string_view what, std::int64_t min, std::int64_t max);
  /// The next token as a finite double.
  double next_double(std::string_view what);
  /// Line of the last token returned (or of the end of the file).
  std::size_t line() const { return token_line_; }
  const std::string& file() const { return file_; }
  /// Throws FormatError at the line of the last token.
  [[noreturn]] void fail(const std::string& problem) const;
  /// Counts the tokens that remain, without consuming them.
  std::size_t remaining_tokens() const;

  struct Token {
    std::string_view text;  // valid while the reader lives
    std::size_t line;
  };
  /// Consumes and returns all remaining tokens.
  std::vector<Token> rest();

 private:
  void skip_space();

  std::string file_;
  std::string text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t token_line_ = 1;
  char comment_;
};

/// Tokens already taken from a TokenReader, read by index: for formats whose
/// layout is known only after counting the tokens. Holds a reference to them.
class TokenList {
 public:
  /// `fallback_line`: the line of errors when there is no token at all.
  TokenList(std::string file, const std::vector<TokenReader::Token>& tokens, std::size_t fallback_line)
      : file_(std::move(file)), t_(tokens), fallback_line_(fallback_line) {}

  /// Throws FormatError at the line of token i (the last one's past the end).
  [[noreturn]] void fail(std::size_t i, const std::string& problem) const;
  /// Token i as an integer in [lo, hi] ("unexpected end of file" past the end).
  std::int64_t get_int(std::size_t i, const std::string& what, std::int64_t lo, std::int64_t hi) const;
  /// Token i as a number, infinities allowed, NaN not.
  double get_double(std::size_t i, const std::string& what) const;

 private:
  std::string file_;
  const std::vector<TokenReader::Token>& t_;
  std::size_t fallback_line_;
};

/// The whole content of the regular file `path`. Throws FormatError naming
/// the file when it does not exist, is a directory or cannot be read.
std::string read_text_file(const std::filesystem::path& path);

/// Runs `parse` and turns running out of memory (std::bad_alloc, or a
/// container's std::length_error) into a FormatError naming `file`: the
/// parsers bound every size by the input, so this means the file declares
/// more than this machine holds.
template <class Parse>
auto with_file_errors(const std::string& file, Parse&& parse) -> decltype(parse());

/// A token in quotes for messages (long tokens shortened).
std::string quoted(std::string_view token);

/// Strict parsers of a whole token (an optional leading '+' is accepted).
/// parse_double accepts "inf"/"nan"; callers check finiteness.
bool parse_int(std::string_view token, std::int64_t& value);
bool parse_double(std::string_view token, double& value);

/// Shortest text that reads back as the same double ("%.17g" fallback).
std::string format_double(double x);

[[noreturn]] void throw_out_of_memory(const std::string& file);

template <class Parse>
auto with_file_errors(const std::string& file, Parse&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const std::bad_alloc&) {
    throw_out_of_memory(file);
  } catch (const std::length_error&) {
    throw_out_of_memory(file);
  }
}

}  // namespace pgm::detail
