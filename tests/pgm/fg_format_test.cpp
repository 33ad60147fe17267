#include "pgm/fg_format.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "pgm/format_error.hpp"
#include "pgm/model_file.hpp"
#include "pgm/uai_format.hpp"

namespace pgm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::filesystem::path kReference = std::filesystem::path(CA_SHARED_DIR) / "data/pgm-reference";

LabelledGraph parse(const std::string& text) {
  std::istringstream in(text);
  return parse_fg(in, "model.fg");
}

void expect_error(const std::string& text, std::size_t line, const std::string& part) {
  try {
    parse(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "model.fg");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("model.fg:" + std::to_string(line) + ": ", 0), 0u) << e.what();
  }
}

TEST(FgFormat, FirstListedVariableChangesFastest) {
  const LabelledGraph m = parse("1\n\n2\n0 1\n2 3\n6\n0 1\n1 2\n2 3\n3 4\n4 5\n5 6\n");
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(m.graph.log_score({a, b}), std::log(a + 2 * b + 1.0), 1e-15);
    }
  }
}

TEST(FgFormat, UnlistedEntriesAreZeroPotentials) {
  const LabelledGraph m = parse("1\n2\n0 1\n2 2\n2\n1 0.5\n2 3\n");
  const Eigen::ArrayXd& t = m.graph.factor(0).log_table();
  EXPECT_EQ(t[0], -kInf);
  EXPECT_NEAR(t[1], std::log(0.5), 1e-15);
  EXPECT_NEAR(t[2], std::log(3.0), 1e-15);
  EXPECT_EQ(t[3], -kInf);
}

TEST(FgFormat, SkipsCommentLines) {
  const LabelledGraph m = parse("# a comment\n1\n# between\n1\n0\n2\n2\n0 1 # trailing\n1 2\n");
  EXPECT_NEAR(m.graph.log_score({1}), std::log(2.0), 1e-15);
}

TEST(FgFormat, MapsNonContiguousLabelsToDenseIndices) {
  const LabelledGraph m = parse("2\n2\n7 3\n2 3\n1\n5 2\n1\n12\n1\n1\n0 4\n");
  EXPECT_EQ(m.labels, (std::vector<std::int64_t>{3, 7, 12}));
  ASSERT_EQ(m.graph.num_variables(), 3);
  EXPECT_EQ(m.graph.cardinalities(), (std::vector<int>{3, 2, 1}));
  // Factor 0 keeps its scope order (7, 3) = dense (1, 0); index 5 = 1 + 2 * 2.
  EXPECT_EQ(m.graph.factor(0).scope(), (std::vector<VarIndex>{1, 0}));
  EXPECT_NEAR(m.graph.log_score({2, 1, 0}), std::log(2.0) + std::log(4.0), 1e-15);
}

TEST(FgFormat, AcceptsCardinalityOneVariables) {
  const LabelledGraph m = parse("1\n2\n0 1\n1 2\n2\n0 1\n1 3\n");
  EXPECT_EQ(m.graph.cardinalities(), (std::vector<int>{1, 2}));
  EXPECT_NEAR(m.graph.log_score({0, 1}), std::log(3.0), 1e-15);
}

TEST(FgFormat, RoundTripsWithLabelsZerosAndIsolatedVariables) {
  FactorGraph g;
  g.add_variable(2);
  g.add_variable(3);
  g.add_variable(1);
  g.add_variable(2);  // in no factor
  Eigen::ArrayXd t(6);
  t << 0.5, -kInf, 1.25, -2.0, -kInf, 3.0;
  g.add_factor({1, 0}, t);
  g.add_factor({2}, Eigen::ArrayXd::Constant(1, 0.75));
  const std::vector<std::int64_t> labels = {4, 10, 11, 20};
  std::ostringstream out;
  write_fg(g, labels, out, "x.fg");
  const LabelledGraph back = parse(out.str());
  EXPECT_EQ(back.labels, labels);
  ASSERT_EQ(back.graph.num_variables(), 4);
  EXPECT_EQ(back.graph.cardinalities(), g.cardinalities());
  ASSERT_EQ(back.graph.num_factors(), 3);  // plus a unary of ones on the isolated variable
  for (FactorIndex f = 0; f < 2; ++f) {
    EXPECT_EQ(back.graph.factor(f).scope(), g.factor(f).scope());
    const Eigen::ArrayXd& a = g.factor(f).log_table();
    const Eigen::ArrayXd& b = back.graph.factor(f).log_table();
    for (Eigen::Index k = 0; k < a.size(); ++k) {
      if (a[k] == -kInf) {
        EXPECT_EQ(b[k], -kInf);
      } else {
        EXPECT_NEAR(a[k], b[k], 1e-14);
      }
    }
  }
  EXPECT_TRUE((back.graph.factor(2).log_table() == 0.0).all());
}

TEST(FgFormat, RejectsMalformedFilesNamingTheLine) {
  expect_error("2\n1\n0\n2\n2\n0 1\n1 1\n", 8, "unexpected end of file");
  expect_error("1\n1\n0\n2\n3\n0 1\n1 1\n2 1\n", 5, "outside [0, 2]");
  expect_error("1\n1\n0\n2\n2\n0 1\n2 1\n", 7, "outside [0, 1]");
  expect_error("1\n1\n0\n2\n2\n0 1\n0 2\n", 7, "index 0 twice");
  expect_error("1\n1\n0\n2\n1\n0 -1\n", 6, "negative");
  expect_error("1\n1\n0\n2\n1\n0 nan\n", 6, "finite");
  expect_error("1\n1\n0\n2\n1\n0 abc\n", 6, "found 'abc'");
  expect_error("1\n2\n3 3\n2 2\n0\n", 3, "twice");
  expect_error("1\n1\n-2\n2\n0\n", 3, "outside");
  expect_error("2\n1\n5\n2\n0\n\n1\n5\n3\n0\n", 9, "cardinality 3 here but 2 at line 4");
  expect_error("1\n1\n0\n2\n0\n9\n", 6, "after the last factor");
}

TEST(FgFormat, WriterRejectsDuplicateLabels) {
  FactorGraph g;
  g.add_variables(2, 2);
  const std::vector<std::int64_t> labels = {3, 3};
  std::ostringstream out;
  EXPECT_THROW(write_fg(g, labels, out, "x.fg"), FormatError);
}

TEST(ModelFile, PicksTheFormatByExtension) {
  EXPECT_EQ(model_format_of("a/b.uai"), ModelFormat::kUai);
  EXPECT_EQ(model_format_of("B.FG"), ModelFormat::kFg);
  EXPECT_THROW(model_format_of("model.txt"), FormatError);
}

TEST(ModelFile, ConvertsBetweenUaiAndFg) {
  const auto dir = std::filesystem::temp_directory_path();
  FactorGraph g;
  g.add_variables(3, 2);
  g.add_variable(3);
  Eigen::ArrayXd t(12);
  for (int k = 0; k < 12; ++k) t[k] = k % 5 == 0 ? -kInf : 0.1 * k;
  g.add_factor({3, 0, 2}, t);
  g.add_pairwise(0, 1, Eigen::MatrixXd::Identity(2, 2));
  g.add_unary(1, Eigen::ArrayXd::Constant(2, 0.5));
  write_model(g, {}, dir / "pgm_convert.uai");
  const LabelledGraph u = read_model(dir / "pgm_convert.uai");
  write_model(u.graph, u.labels, dir / "pgm_convert.fg");
  const LabelledGraph f = read_model(dir / "pgm_convert.fg");
  EXPECT_EQ(f.labels, (std::vector<std::int64_t>{0, 1, 2, 3}));
  ASSERT_EQ(f.graph.num_factors(), g.num_factors());
  for (int a0 = 0; a0 < 2; ++a0)
    for (int a1 = 0; a1 < 2; ++a1)
      for (int a2 = 0; a2 < 2; ++a2)
        for (int a3 = 0; a3 < 3; ++a3) {
          const Assignment a = {a0, a1, a2, a3};
          const double x = g.log_score(a);
          if (x == -kInf) {
            EXPECT_EQ(f.graph.log_score(a), -kInf);
          } else {
            EXPECT_NEAR(f.graph.log_score(a), x, 1e-12);
          }
        }
  std::filesystem::remove(dir / "pgm_convert.uai");
  std::filesystem::remove(dir / "pgm_convert.fg");
}

TEST(FgReference, ReadsTheLibdaiTestGraphs) {
  if (!std::filesystem::exists(kReference / "testfast.fg")) {
    GTEST_SKIP() << "reference data not found at " << kReference;
  }
  const LabelledGraph grid = read_fg(kReference / "testfast.fg");
  EXPECT_EQ(grid.graph.num_variables(), 16);
  EXPECT_EQ(grid.graph.num_factors(), 40);
  const LabelledGraph hoi = read_fg(kReference / "hoi1.fg");
  EXPECT_EQ(hoi.labels, (std::vector<std::int64_t>{0, 1, 2, 4, 6, 7}));
  EXPECT_EQ(hoi.graph.num_factors(), 3);
  EXPECT_EQ(hoi.graph.max_arity(), 3);
  // Factor 0 lists labels (2, 6, 7) with 0.83464115122831 at index 2: 2 -> 0, 6 -> 1, 7 -> 0.
  EXPECT_EQ(hoi.graph.factor(0).scope(), (std::vector<VarIndex>{2, 4, 5}));
  Assignment a(6, 0);
  a[4] = 1;  // label 6
  EXPECT_NEAR(hoi.graph.factor(0).log_table()[static_cast<Eigen::Index>(hoi.graph.factor(0).index_of(a))],
              std::log(0.83464115122831), 1e-14);
}

}  // namespace
}  // namespace pgm
