// Inputs that once made the readers allocate gigabytes, overflow an integer
// or let a library's exception escape without the file's name: each reader
// must answer with a FormatError naming the file.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/fg_format.hpp"
#include "pgm/format_error.hpp"
#include "pgm/model_file.hpp"
#include "pgm/uai_format.hpp"

namespace pgm {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// `read` throws a FormatError for `file` whose message contains `part`.
template <class Read>
void expect_error(Read&& read, const std::string& file, const std::string& part) {
  try {
    read();
    ADD_FAILURE() << "no error; expected one containing '" << part << "'";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_TRUE(contains(e.what(), part)) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(file, 0), 0u) << e.what();
  }
}

UaiModel parse_model(const std::string& text) {
  std::istringstream in(text);
  return parse_uai(in, "model.uai");
}

LabelledGraph parse_fg_text(const std::string& text) {
  std::istringstream in(text);
  return parse_fg(in, "model.fg");
}

FactorGraph three_variables() {
  FactorGraph g;
  g.add_variables(3, 3);
  return g;
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("pgm_malformed_" + name);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(UaiFormat, RejectsAFactorCountTheFileCannotHold) {
  expect_error([] { parse_model("MARKOV\n1\n2\n600000000\n"); }, "model.uai", "600000000 factors");
  expect_error([] { parse_model("MARKOV\n1\n2\n2000000000\n"); }, "model.uai", "2000000000 factors");
  // Two factors need at least four more tokens.
  expect_error([] { parse_model("MARKOV\n1\n2\n2\n1 0\n"); }, "model.uai", "2 factors");
}

TEST(UaiEvidence, SampleCountsDoNotOverflow) {
  const FactorGraph g = three_variables();
  // 1 + 3 * (2 * 3074457345618258603 + 1) is 6 modulo 2^64: the token count
  // of the file, so wrapping arithmetic took it for three samples.
  expect_error(
      [&] {
        std::istringstream in("3 3074457345618258603 0 0 0 0\n");
        parse_uai_evidence(in, "model.evid", g);
      },
      "model.evid", "expected 6 tokens after the count 3, found 5");
  expect_error(
      [&] {
        std::istringstream in("3 8000000000000000001 1 1\n");
        parse_uai_evidence(in, "model.evid", g);
      },
      "model.evid", "expected 6 tokens after the count 3");
  expect_error(
      [&] {
        std::istringstream in("1 9223372036854775807\n");
        parse_uai_evidence(in, "model.evid", g);
      },
      "model.evid", "expected 2 tokens after the count 1, found 1");
}

TEST(UaiSolution, RejectsACardinalityLongerThanTheRestOfTheFile) {
  expect_error(
      [] {
        std::istringstream in("MAR\n1\n2000000000 0.5\n");
        parse_uai_solution(in, "model.MAR", nullptr);
      },
      "model.MAR", "only 1 tokens follow");
}

TEST(FgFormat, RejectsAFactorCountTheFileCannotHold) {
  expect_error([] { parse_fg_text("600000000\n"); }, "model.fg", "600000000 factors");
  expect_error([] { parse_fg_text("2000000000\n1\n0\n"); }, "model.fg", "2000000000 factors");
}

TEST(FgFormat, RejectsSparseTablesBeyondTheModelLimit) {
  // A few bytes declaring a dense table of 10^8 entries with none listed.
  expect_error([] { parse_fg_text("1\n1\n0\n100000000\n0\n"); }, "model.fg", "would be too large");
  // Each table fits alone, together they do not.
  expect_error([] { parse_fg_text("2\n1\n0\n40000000\n0\n\n1\n1\n40000000\n0\n"); }, "model.fg",
               "at most 67108864 entries in all");
}

TEST(ModelFiles, ADirectoryIsAnErrorNamingIt) {
  const auto dir = temp_dir("model.uai");
  const std::string name = dir.string();
  const FactorGraph g = three_variables();
  expect_error([&] { read_uai(dir); }, name, "is a directory");
  expect_error([&] { read_model(dir); }, name, "is a directory");
  expect_error([&] { read_uai_evidence(dir, g); }, name, "is a directory");
  expect_error([&] { read_uai_solution(dir, &g); }, name, "is a directory");
  const auto fg_dir = temp_dir("model.fg");
  expect_error([&] { read_fg(fg_dir); }, fg_dir.string(), "is a directory");
  expect_error([&] { read_crf_model(dir); }, name, "is a directory");
  expect_error([&] { read_crf_dataset(dir); }, name, "is a directory");
}

TEST(ModelFiles, AStreamThatCannotBeReadIsAnErrorNamingIt) {
  const auto dir = temp_dir("stream");
  std::ifstream in(dir, std::ios::binary);
  ASSERT_TRUE(in.is_open());
  expect_error([&] { parse_uai(in, "stream.uai"); }, "stream.uai", "read error");
}

TEST(CrfModelFile, ANumberTooLargeForADoubleIsAFormatError) {
  expect_error([] { parse_crf_model("{\"format\": 1e9999}", "model.json"); }, "model.json", "not valid JSON");
  expect_error([] { parse_crf_model("[-1e400]", "model.json"); }, "model.json", "not valid JSON");
}

TEST(CrfModelFile, RejectsIntegersOutsideTheIntRange) {
  expect_error([] { parse_crf_model(R"({"format": "pgm-crf-model", "version": 4294967297})", "model.json"); },
               "model.json", "version: integer 4294967297 is outside");
  expect_error([] { parse_crf_model(R"({"format": "pgm-crf-model", "version": -4294967295})", "model.json"); },
               "model.json", "is outside");
}

TEST(CrfModelFile, RejectsMoreWeightsThanTheFileCanHold) {
  // 1000 classes at both ends of an edge type with 1000 features: 10^9 weights
  // declared by about 20 kB of names.
  std::string classes, features, weights;
  for (int k = 0; k < 1000; ++k) {
    const std::string sep = k ? "," : "";
    classes += sep + "\"c" + std::to_string(k) + "\"";
    features += sep + "\"f" + std::to_string(k) + "\"";
    weights += sep + R"({"feature": "f)" + std::to_string(k) + R"(", "tie": "full"})";
  }
  const std::string text =
      R"({"format": "pgm-crf-model", "version": 1, "node_types": [{"name": "n", "classes": [)" + classes +
      R"(], "features": [], "bias": true, "unary_mode": "linear", "confidence_floor": 0.5}], "edge_types": [{"name": "e",
      "first": "n", "second": "n", "features": [)" +
      features + R"(], "bias": false, "weights": [)" + weights + "]}]}";
  expect_error([&] { parse_crf_model(text, "model.json"); }, "model.json", "declares more weights");
}

}  // namespace
}  // namespace pgm
