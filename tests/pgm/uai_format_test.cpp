#include "pgm/uai_format.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "pgm/format_error.hpp"

namespace pgm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

UaiModel parse(const std::string& text) {
  std::istringstream in(text);
  return parse_uai(in, "model.uai");
}

// Parsing `text` throws a FormatError at `line` whose message contains `part`.
void expect_model_error(const std::string& text, std::size_t line, const std::string& part) {
  try {
    parse(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "model.uai");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("model.uai:" + std::to_string(line) + ": ", 0), 0u) << e.what();
  }
}

FactorGraph random_graph(std::mt19937& rng) {
  FactorGraph g;
  std::uniform_int_distribution<int> card(1, 3);
  for (int v = 0; v < 5; ++v) g.add_variable(card(rng));
  std::uniform_real_distribution<double> value(-3.0, 3.0);
  std::bernoulli_distribution zero(0.2);
  const std::vector<std::vector<VarIndex>> scopes = {{0}, {1, 0}, {2, 3, 4}, {4, 1}, {}, {3}};
  for (const auto& scope : scopes) {
    std::size_t size = 1;
    for (VarIndex v : scope) size *= static_cast<std::size_t>(g.cardinality(v));
    Eigen::ArrayXd t(static_cast<Eigen::Index>(size));
    for (Eigen::Index k = 0; k < t.size(); ++k) t[k] = zero(rng) ? -kInf : value(rng);
    g.add_factor(scope, t);
  }
  return g;
}

void expect_same_graph(const FactorGraph& a, const FactorGraph& b) {
  ASSERT_EQ(a.num_variables(), b.num_variables());
  ASSERT_EQ(a.num_factors(), b.num_factors());
  EXPECT_EQ(a.cardinalities(), b.cardinalities());
  for (FactorIndex f = 0; f < a.num_factors(); ++f) {
    const Factor& fa = a.factor(f);
    const Factor& fb = b.factor(f);
    ASSERT_EQ(fa.scope(), fb.scope());
    for (Eigen::Index k = 0; k < fa.log_table().size(); ++k) {
      const double x = fa.log_table()[k];
      const double y = fb.log_table()[k];
      if (x == -kInf) {
        EXPECT_EQ(y, -kInf);
      } else {
        EXPECT_NEAR(x, y, 1e-12 * (1.0 + std::abs(x)));
      }
    }
  }
}

TEST(UaiFormat, ConvertsTheLastScopeVariableFastestOrder) {
  // Factor on (0, 1) with cardinalities 2 and 3: UAI entry a * 3 + b.
  const UaiModel m = parse("MARKOV\n2\n2 3\n1\n2 0 1\n6\n1 2 3\n4 5 6\n");
  EXPECT_EQ(m.type, UaiModelType::kMarkov);
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(m.graph.log_score({a, b}), std::log(a * 3 + b + 1.0), 1e-15);
    }
  }
}

TEST(UaiFormat, KeepsTheScopeOrderOfTheFile) {
  const UaiModel m = parse("MARKOV 2 2 3 1 2 1 0 6 1 2 3 4 5 6");
  EXPECT_EQ(m.graph.factor(0).scope(), (std::vector<VarIndex>{1, 0}));
  // Scope (1, 0): the UAI index is b * 2 + a for b of variable 1.
  EXPECT_NEAR(m.graph.log_score({1, 2}), std::log(2 * 2 + 1 + 1.0), 1e-15);
}

TEST(UaiFormat, ReadsBayesNetworksAsTables) {
  const UaiModel m = parse("BAYES\n2\n2 2\n2\n1 0\n2 0 1\n2\n0.3 0.7\n4\n0.9 0.1\n0.2 0.8\n");
  EXPECT_EQ(m.type, UaiModelType::kBayes);
  EXPECT_NEAR(std::exp(m.graph.log_score({1, 0})), 0.7 * 0.2, 1e-15);
}

TEST(UaiFormat, TokensMaySpanLinesAndAnyWhitespace) {
  const UaiModel m = parse("MARKOV\r\n1\t\n3\n\n 1\n1\n0   3 0.5\n\t0.25\r\n0.25");
  ASSERT_EQ(m.graph.num_variables(), 1);
  EXPECT_NEAR(std::exp(m.graph.log_score({0})), 0.5, 1e-15);
}

TEST(UaiFormat, ZeroPotentialsBecomeMinusInfinity) {
  const UaiModel m = parse("MARKOV 1 2 1 1 0 2 0 1");
  EXPECT_EQ(m.graph.factor(0).log_table()[0], -kInf);
  EXPECT_EQ(m.graph.log_score({1}), 0.0);
}

TEST(UaiFormat, RoundTripsRandomModels) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const FactorGraph g = random_graph(rng);
    std::ostringstream out;
    write_uai(g, out, "x.uai");
    const UaiModel back = parse(out.str());
    expect_same_graph(g, back.graph);
  }
}

TEST(UaiFormat, RoundTripsThroughAFile) {
  std::mt19937 rng(3);
  const FactorGraph g = random_graph(rng);
  const auto path = std::filesystem::temp_directory_path() / "pgm_uai_round_trip.uai";
  write_uai(g, path, UaiModelType::kBayes);
  const UaiModel back = read_uai(path);
  EXPECT_EQ(back.type, UaiModelType::kBayes);
  expect_same_graph(g, back.graph);
  std::filesystem::remove(path);
}

TEST(UaiFormat, RejectsMalformedModelsNamingTheLine) {
  expect_model_error("MRF\n1\n2\n", 1, "expected MARKOV or BAYES");
  expect_model_error("MARKOV\n2\n2 2\n1\n2 0 1\n4\n1 2 3\n", 8, "unexpected end of file");
  expect_model_error("MARKOV\n2\n2 2\n1\n2 0 1\n3\n1 2 3\n", 6, "expected 4 table entries");
  expect_model_error("MARKOV\n1\n2\n1\n1 0\n2\n1 x\n", 7, "found 'x'");
  expect_model_error("MARKOV\n1\n2\n1\n1 0\n2\n1 -0.5\n", 7, "negative");
  expect_model_error("MARKOV\n1\n2\n1\n1 0\n2\nnan 1\n", 7, "finite");
  expect_model_error("MARKOV\n1\n2\n1\n1 0\n2\n1\ninf\n", 8, "finite");
  expect_model_error("MARKOV\n1\n2\n1\n1 3\n2\n1 1\n", 5, "outside [0, 0]");
  expect_model_error("MARKOV\n2\n2 2\n1\n2 1 1\n4\n1 1 1 1\n", 5, "twice");
  expect_model_error("MARKOV\n1\n0\n", 3, "cardinality");
  expect_model_error("MARKOV\n1\n2.5\n", 3, "an integer");
  expect_model_error("MARKOV\n1\n2\n1\n1 0\n2\n1 1\n7\n", 8, "after the last factor");
  expect_model_error("", 1, "unexpected end of file");
}

TEST(UaiFormat, ReportsAMissingFile) { EXPECT_THROW(read_uai("/nonexistent/model.uai"), FormatError); }

Evidence parse_evidence(const std::string& text, const FactorGraph& g) {
  std::istringstream in(text);
  return parse_uai_evidence(in, "model.evid", g);
}

FactorGraph three_variables() {
  FactorGraph g;
  g.add_variables(3, 3);
  return g;
}

TEST(UaiEvidence, ReadsThe2014Form) {
  EXPECT_EQ(parse_evidence("2 0 1 2 2\n", three_variables()), (Evidence{{0, 1}, {2, 2}}));
}

TEST(UaiEvidence, ReadsTheOlderFormWithASampleCount) {
  EXPECT_EQ(parse_evidence("1\n2 0 1 2 2\n", three_variables()), (Evidence{{0, 1}, {2, 2}}));
  EXPECT_EQ(parse_evidence("1 1 1 0", three_variables()), (Evidence{{1, 0}}));
}

TEST(UaiEvidence, EmptyFilesAndZeroCountsAreNoEvidence) {
  EXPECT_TRUE(parse_evidence("", three_variables()).empty());
  EXPECT_TRUE(parse_evidence("0", three_variables()).empty());
  EXPECT_TRUE(parse_evidence("1 0\n", three_variables()).empty());
}

TEST(UaiEvidence, RoundTrips) {
  const Evidence e = {{2, 0}, {0, 2}};
  std::ostringstream out;
  write_uai_evidence(e, out);
  EXPECT_EQ(parse_evidence(out.str(), three_variables()), e);
}

TEST(UaiEvidence, RejectsBadEvidenceNamingTheLine) {
  const FactorGraph g = three_variables();
  auto expect_error = [&](const std::string& text, std::size_t line, const std::string& part) {
    try {
      parse_evidence(text, g);
      ADD_FAILURE() << text;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("model.evid:", 0), 0u);
    }
  };
  expect_error("2 0 1\n2\n", 1, "expected 4 tokens");
  expect_error("1\n3 1\n", 2, "outside [0, 2]");
  expect_error("1\n0 3\n", 2, "outside [0, 2]");
  expect_error("2 0 1\n0 2\n", 2, "observed twice");
  expect_error("1 a 1\n", 1, "an integer");
  expect_error("2 1 1 0 1 2 1\n", 1, "2 samples");
}

UaiSolution parse_solution(const std::string& text, const FactorGraph* g = nullptr) {
  std::istringstream in(text);
  return parse_uai_solution(in, "model.uai.MAR", g);
}

TEST(UaiSolution, RoundTripsEveryTask) {
  UaiSolution mar;
  mar.task = UaiTask::kMar;
  mar.marginals = {Eigen::ArrayXd::Constant(2, 0.5), (Eigen::ArrayXd(3) << 0.1, 0.2, 0.7).finished()};
  UaiSolution pr;
  pr.task = UaiTask::kPr;
  pr.log10_z = -12.345678901234567;
  UaiSolution map;
  map.task = UaiTask::kMap;
  map.assignment = {1, 0, 2};
  for (const UaiSolution& s : {mar, pr, map}) {
    std::ostringstream out;
    write_uai_solution(s, out);
    const UaiSolution back = parse_solution(out.str());
    EXPECT_EQ(back.task, s.task);
    EXPECT_EQ(back.assignment, s.assignment);
    EXPECT_EQ(back.log10_z, s.log10_z);
    ASSERT_EQ(back.marginals.size(), s.marginals.size());
    for (std::size_t v = 0; v < s.marginals.size(); ++v) {
      EXPECT_TRUE((back.marginals[v] == s.marginals[v]).all());
    }
  }
}

TEST(UaiSolution, WritesTheDocumentedLayout) {
  UaiSolution mar;
  mar.task = UaiTask::kMar;
  mar.marginals = {(Eigen::ArrayXd(2) << 0.25, 0.75).finished(), Eigen::ArrayXd::Ones(1)};
  std::ostringstream out;
  write_uai_solution(mar, out, 6);
  EXPECT_EQ(out.str(), "MAR\n2 2 0.25 0.75 1 1\n");
  UaiSolution pr;
  pr.task = UaiTask::kPr;
  pr.log10_z = -kInf;
  std::ostringstream out_pr;
  write_uai_solution(pr, out_pr);
  EXPECT_EQ(out_pr.str(), "PR\n-inf\n");
  EXPECT_EQ(parse_solution(out_pr.str()).log10_z, -kInf);
}

TEST(UaiSolution, ReadsTheOlderFormsWithAnEvidenceCount) {
  EXPECT_EQ(parse_solution("MPE\n1\n3 0 1 1\n").assignment, (Assignment{0, 1, 1}));
  EXPECT_EQ(parse_solution("MAP 3 1 1 1").assignment, (Assignment{1, 1, 1}));
  EXPECT_EQ(parse_solution("PR\n1\n-3.5\n").log10_z, -3.5);
  const UaiSolution m = parse_solution("MAR\n1\n1 2 0.4 0.6\n");
  ASSERT_EQ(m.marginals.size(), 1u);
  EXPECT_EQ(m.marginals[0][1], 0.6);
}

TEST(UaiSolution, ChecksAgainstTheModel) {
  const FactorGraph g = three_variables();
  EXPECT_NO_THROW(parse_solution("MAP 3 0 1 2", &g));
  EXPECT_THROW(parse_solution("MAP 2 0 1", &g), FormatError);
  EXPECT_THROW(parse_solution("MAP 3 0 1 3", &g), FormatError);
  EXPECT_THROW(parse_solution("MAR 3 3 1 0 0 3 1 0 0 2 1 0", &g), FormatError);
}

TEST(UaiSolution, RejectsMalformedSolutionsNamingTheLine) {
  auto expect_error = [](const std::string& text, std::size_t line, const std::string& part) {
    try {
      parse_solution(text);
      ADD_FAILURE() << text;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error("BEL\n1 2 0.5 0.5\n", 1, "unknown task");
  expect_error("MAR\n1\n2 0.5 1.5\n", 3, "outside [0, 1]");
  expect_error("MAR\n2\n2 0.5 0.5\n", 3, "unexpected end of file");
  expect_error("MAR\n1\n2 0.5 nan\n", 3, "a number");
  expect_error("PR\n1.0 2.0\n", 2, "after the solution");
  expect_error("MAP\n2\n0 x\n", 3, "an integer");
}

}  // namespace
}  // namespace pgm
