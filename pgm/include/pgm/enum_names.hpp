#pragma once
// Name tables for enums: one constexpr table of {value, name} per enum, from
// which its to_string, its parser and its list of names (for help texts and
// registries) all follow.
//
//   constexpr pgm::EnumName<Colour> kColourNames[] = {
//       {Colour::kRed, "red"}, {Colour::kGreen, "green"}, {Colour::kGreen, "lime", pgm::kAlias}};
//   std::string to_string(Colour c) { return std::string(pgm::name_of(kColourNames, c)); }
//   Colour parse_colour(std::string_view text) {
//     return pgm::parse_name<pgm::OptionsError>(kColourNames, text, "colour");
//   }
//   // throws OptionsError("unknown colour 'blue' (expected red or green)")
//
// An alias entry is accepted by the parser but never printed: name_of gives
// the first entry that is not an alias, and names_of lists only those.
//
// The error message is a format (NameMessage) with the placeholders {what},
// {text} and {names}; {names} is the accepted names, each between `quote`,
// joined by ", " and `last_separator` before the last one.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace pgm {

/// Marks a table entry the parser accepts but name_of and names_of skip.
inline constexpr bool kAlias = true;

/// One entry of an enum's name table.
template <class E>
struct EnumName {
  E value;
  std::string_view name;
  bool alias = false;
};

/// How parse_name words its error; see the header comment.
struct NameMessage {
  std::string_view format;
  std::string_view quote;
  std::string_view last_separator;
};

/// "unknown <what> '<text>' (expected a, b or c)".
inline constexpr NameMessage kUnknownNameMessage{"unknown {what} '{text}' (expected {names})", "", " or "};

/// "<what>: expected \"a\", \"b\" or \"c\", found \"<text>\"".
inline constexpr NameMessage kExpectedFoundMessage{"{what}: expected {names}, found \"{text}\"", "\"", " or "};

/// "<what>: expected 'a', 'b' or 'c', got '<text>'" (the solvers' options).
inline constexpr NameMessage kExpectedGotMessage{"{what}: expected {names}, got '{text}'", "'", " or "};

/// The name of `value`: its first entry that is not an alias, or `fallback`
/// when the table has none.
template <class E>
constexpr std::string_view name_of(std::span<const EnumName<E>> table, E value, std::string_view fallback = "?") {
  for (const EnumName<E>& e : table)
    if (!e.alias && e.value == value) return e.name;
  return fallback;
}

template <class E, std::size_t N>
constexpr std::string_view name_of(const EnumName<E> (&table)[N], E value, std::string_view fallback = "?") {
  return name_of(std::span<const EnumName<E>>(table), value, fallback);
}

/// The value named exactly `text` (aliases included), if any.
template <class E>
constexpr std::optional<E> find_name(std::span<const EnumName<E>> table, std::string_view text) {
  for (const EnumName<E>& e : table)
    if (e.name == text) return e.value;
  return std::nullopt;
}

template <class E, std::size_t N>
constexpr std::optional<E> find_name(const EnumName<E> (&table)[N], std::string_view text) {
  return find_name(std::span<const EnumName<E>>(table), text);
}

/// The names of the table in order, aliases left out.
template <class E>
std::vector<std::string_view> names_of(std::span<const EnumName<E>> table) {
  std::vector<std::string_view> out;
  for (const EnumName<E>& e : table)
    if (!e.alias) out.push_back(e.name);
  return out;
}

template <class E, std::size_t N>
std::vector<std::string_view> names_of(const EnumName<E> (&table)[N]) {
  return names_of(std::span<const EnumName<E>>(table));
}

/// `names` each between `quote`, joined by ", " and `last_separator` before
/// the last: "a, b or c".
inline std::string join_names(std::span<const std::string_view> names, std::string_view quote = "",
                              std::string_view last_separator = " or ") {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? last_separator : std::string_view(", ");
    out += quote;
    out += names[i];
    out += quote;
  }
  return out;
}

/// The message parse_name throws for `text`: `message.format` with {what},
/// {text} and {names} replaced.
template <class E>
std::string name_error_message(std::span<const EnumName<E>> table, std::string_view text, std::string_view what,
                               const NameMessage& message = kUnknownNameMessage) {
  const std::vector<std::string_view> names = names_of(table);
  const std::string list = join_names(names, message.quote, message.last_separator);
  std::string out;
  const std::string_view f = message.format;
  for (std::size_t i = 0; i < f.size();) {
    if (f.compare(i, 6, "{what}") == 0) {
      out += what;
      i += 6;
    } else if (f.compare(i, 6, "{text}") == 0) {
      out += text;
      i += 6;
    } else if (f.compare(i, 7, "{names}") == 0) {
      out += list;
      i += 7;
    } else {
      out += f[i++];
    }
  }
  return out;
}

template <class E, std::size_t N>
std::string name_error_message(const EnumName<E> (&table)[N], std::string_view text, std::string_view what,
                               const NameMessage& message = kUnknownNameMessage) {
  return name_error_message(std::span<const EnumName<E>>(table), text, what, message);
}

/// The value named exactly `text`; otherwise throws Error(message) naming
/// `what`, `text` and the accepted names.
template <class Error, class E>
E parse_name(std::span<const EnumName<E>> table, std::string_view text, std::string_view what,
             const NameMessage& message = kUnknownNameMessage) {
  if (const std::optional<E> v = find_name(table, text)) return *v;
  throw Error(name_error_message(table, text, what, message));
}

template <class Error, class E, std::size_t N>
E parse_name(const EnumName<E> (&table)[N], std::string_view text, std::string_view what,
             const NameMessage& message = kUnknownNameMessage) {
  return parse_name<Error>(std::span<const EnumName<E>>(table), text, what, message);
}

}  // namespace pgm
