#include "text_io.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <istream>
#include <iterator>
#include <sstream>
#include <system_error>

namespace pgm::detail {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

}  // namespace

void TokenList::fail(std::size_t i, const std::string& problem) const {
  throw FormatError(file_, i < t_.size() ? t_[i].line : (t_.empty() ? fallback_line_ : t_.back().line), problem);
}

std::int64_t TokenList::get_int(std::size_t i, const std::string& what, std::int64_t lo, std::int64_t hi) const {
  std::int64_t x = 0;
  if (i >= t_.size()) fail(i, "unexpected end of file, expected " + what);
  if (!parse_int(t_[i].text, x)) fail(i, "expected " + what + " (an integer), found " + quoted(t_[i].text));
  if (x < lo || x > hi) {
    fail(i, what + " " + std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return x;
}

double TokenList::get_double(std::size_t i, const std::string& what) const {
  double x = 0.0;
  if (i >= t_.size()) fail(i, "unexpected end of file, expected " + what);
  if (!parse_double(t_[i].text, x) || std::isnan(x)) {
    fail(i, "expected " + what + " (a number), found " + quoted(t_[i].text));
  }
  return x;
}

std::string quoted(std::string_view token) {
  constexpr std::size_t kMaxShown = 40;
  std::string s(token.substr(0, kMaxShown));
  if (token.size() > kMaxShown) s += "...";
  return "'" + s + "'";
}

TokenReader::TokenReader(std::istream& in, std::string file, char comment) : file_(std::move(file)), comment_(comment) {
  // A stream on a directory throws from its buffer (libstdc++'s
  // "basic_filebuf::underflow"); report it as a read error of the file.
  try {
    text_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::ios_base::failure& e) {
    throw FormatError(file_, 0, std::string("read error: ") + e.what());
  }
  if (in.bad()) throw FormatError(file_, 0, "read error");
}

TokenReader::TokenReader(std::string text, std::string file, char comment)
    : file_(std::move(file)), text_(std::move(text)), comment_(comment) {}

TokenReader TokenReader::from_file(const std::filesystem::path& path, char comment) {
  return TokenReader(read_text_file(path), path.string(), comment);
}

std::string read_text_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw FormatError(path.string(), 0, "is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FormatError(path.string(), 0, std::string("cannot open for reading: ") + std::strerror(errno));
  }
  std::string text;
  try {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::ios_base::failure& e) {
    throw FormatError(path.string(), 0, std::string("read error: ") + e.what());
  } catch (const std::bad_alloc&) {
    throw_out_of_memory(path.string());
  }
  if (in.bad()) throw FormatError(path.string(), 0, "read error");
  return text;
}

void throw_out_of_memory(const std::string& file) {
  throw FormatError(file, 0, "out of memory while reading (the sizes the file declares do not fit in memory)");
}

void TokenReader::skip_space() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (is_space(c)) {
      ++pos_;
    } else if (comment_ != '\0' && c == comment_) {
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    } else {
      return;
    }
  }
}

bool TokenReader::at_end() {
  skip_space();
  if (pos_ >= text_.size()) {
    token_line_ = line_;
    return true;
  }
  return false;
}

std::string_view TokenReader::next(std::string_view what) {
  skip_space();
  token_line_ = line_;
  if (pos_ >= text_.size()) {
    fail("unexpected end of file, expected " + std::string(what));
  }
  const std::size_t begin = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
  return std::string_view(text_).substr(begin, pos_ - begin);
}

bool parse_int(std::string_view token, std::int64_t& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

bool parse_double(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

std::vector<TokenReader::Token> TokenReader::rest() {
  std::vector<Token> tokens;
  while (!at_end()) {
    const std::string_view t = next("a token");
    tokens.push_back({t, token_line_});
  }
  return tokens;
}

std::int64_t TokenReader::next_int(std::string_view what, std::int64_t min, std::int64_t max) {
  const std::string_view t = next(what);
  std::int64_t value = 0;
  if (!parse_int(t, value)) {
    fail("expected " + std::string(what) + " (an integer), found " + quoted(t));
  }
  if (value < min || value > max) {
    fail(std::string(what) + " " + std::string(t) + " is outside [" + std::to_string(min) + ", " + std::to_string(max) +
         "]");
  }
  return value;
}

double TokenReader::next_double(std::string_view what) {
  const std::string_view t = next(what);
  double value = 0.0;
  if (!parse_double(t, value)) {
    fail("expected " + std::string(what) + " (a number), found " + quoted(t));
  }
  if (!std::isfinite(value)) {
    fail("expected " + std::string(what) + " (a finite number), found " + quoted(t));
  }
  return value;
}

void TokenReader::fail(const std::string& problem) const { throw FormatError(file_, token_line_, problem); }

std::size_t TokenReader::remaining_tokens() const {
  std::size_t count = 0;
  std::size_t p = pos_;
  while (p < text_.size()) {
    const char c = text_[p];
    if (is_space(c)) {
      ++p;
    } else if (comment_ != '\0' && c == comment_) {
      while (p < text_.size() && text_[p] != '\n') ++p;
    } else {
      ++count;
      while (p < text_.size() && !is_space(text_[p])) ++p;
    }
  }
  return count;
}

std::string format_double(double x) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  if (ec != std::errc()) {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
  }
  return std::string(buf, end);
}

}  // namespace pgm::detail
