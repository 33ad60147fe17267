#include "pgm/enum_names.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "pgm/errors.hpp"

namespace {

enum class Colour { kRed, kGreen, kBlue, kUnnamed };

constexpr pgm::EnumName<Colour> kColours[] = {
    {Colour::kRed, "red"}, {Colour::kGreen, "green"}, {Colour::kGreen, "lime", pgm::kAlias}, {Colour::kBlue, "blue"}};

enum class Pair { kOne, kTwo };
constexpr pgm::EnumName<Pair> kPair[] = {{Pair::kOne, "one"}, {Pair::kTwo, "two"}};

enum class Single { kOnly };
constexpr pgm::EnumName<Single> kSingle[] = {{Single::kOnly, "only"}};

// name_of is usable in constant expressions.
static_assert(pgm::name_of(kColours, Colour::kGreen) == "green");
static_assert(pgm::find_name(kColours, "lime") == Colour::kGreen);

template <class Error, class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(EnumNames, NameOfGivesTheFirstNonAliasEntryOrTheFallback) {
  EXPECT_EQ(pgm::name_of(kColours, Colour::kRed), "red");
  EXPECT_EQ(pgm::name_of(kColours, Colour::kGreen), "green");
  EXPECT_EQ(pgm::name_of(kColours, Colour::kBlue), "blue");
  EXPECT_EQ(pgm::name_of(kColours, Colour::kUnnamed), "?");
  EXPECT_EQ(pgm::name_of(kColours, Colour::kUnnamed, "red"), "red");
}

TEST(EnumNames, ParseAcceptsEveryNameAndAliasAndRoundTrips) {
  for (Colour c : {Colour::kRed, Colour::kGreen, Colour::kBlue})
    EXPECT_EQ(pgm::parse_name<pgm::OptionsError>(kColours, pgm::name_of(kColours, c), "colour"), c);
  EXPECT_EQ(pgm::parse_name<pgm::OptionsError>(kColours, "lime", "colour"), Colour::kGreen);
  EXPECT_FALSE(pgm::find_name(kColours, "Red").has_value());  // exact match only
  EXPECT_FALSE(pgm::find_name(kColours, "").has_value());
}

TEST(EnumNames, NamesOfListsTheTableInOrderWithoutAliases) {
  const std::vector<std::string_view> names = pgm::names_of(kColours);
  EXPECT_EQ(names, (std::vector<std::string_view>{"red", "green", "blue"}));
}

TEST(EnumNames, JoinNames) {
  const std::vector<std::string_view> three{"a", "b", "c"};
  EXPECT_EQ(pgm::join_names(three), "a, b or c");
  EXPECT_EQ(pgm::join_names(three, "\""), "\"a\", \"b\" or \"c\"");
  EXPECT_EQ(pgm::join_names(three, "", ", "), "a, b, c");
  const std::vector<std::string_view> two{"a", "b"};
  EXPECT_EQ(pgm::join_names(two), "a or b");
  const std::vector<std::string_view> one{"a"};
  EXPECT_EQ(pgm::join_names(one), "a");
  EXPECT_EQ(pgm::join_names({}), "");
}

TEST(EnumNames, ParseThrowsTheGivenTypeWithTheDefaultMessage) {
  EXPECT_EQ(message_of<pgm::OptionsError>([] { pgm::parse_name<pgm::OptionsError>(kColours, "mauve", "colour"); }),
            "unknown colour 'mauve' (expected red, green or blue)");
  EXPECT_EQ(message_of<pgm::ModelError>([] { pgm::parse_name<pgm::ModelError>(kPair, "", "pair"); }),
            "unknown pair '' (expected one or two)");
  EXPECT_EQ(message_of<std::invalid_argument>([] { pgm::parse_name<std::invalid_argument>(kSingle, "x", "thing"); }),
            "unknown thing 'x' (expected only)");
}

TEST(EnumNames, ParseUsesThePerTableMessageFormat) {
  EXPECT_EQ(message_of<pgm::OptionsError>(
                [] { pgm::parse_name<pgm::OptionsError>(kColours, "mauve", "colour", pgm::kExpectedFoundMessage); }),
            "colour: expected \"red\", \"green\" or \"blue\", found \"mauve\"");
  constexpr pgm::NameMessage one_of{"unknown {what} '{text}' (expected one of: {names})", "", ", "};
  EXPECT_EQ(
      message_of<pgm::OptionsError>([&] { pgm::parse_name<pgm::OptionsError>(kColours, "mauve", "colour", one_of); }),
      "unknown colour 'mauve' (expected one of: red, green, blue)");
  // A format may leave out {names} and give its own wording; braces that are
  // no placeholder are copied.
  constexpr pgm::NameMessage own{"{what} {x}: expected red (or crimson), found '{text}'", "", " or "};
  EXPECT_EQ(message_of<pgm::OptionsError>([&] { pgm::parse_name<pgm::OptionsError>(kColours, "{", "colour", own); }),
            "colour {x}: expected red (or crimson), found '{'");
}

TEST(EnumNames, ErrorMessageMatchesWhatParseThrows) {
  EXPECT_EQ(pgm::name_error_message(kPair, "three", "pair"), "unknown pair 'three' (expected one or two)");
}

}  // namespace
