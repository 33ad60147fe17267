#pragma once
// The UAI inference-competition formats (UAI 2008-2014): models (.uai),
// evidence (.evid) and solutions (MAR, PR, MAP).
//
// Model: the word MARKOV or BAYES, the number of variables, their
// cardinalities, the number of factors, one scope per factor (`k v1 ... vk`,
// 0-based), then per factor the number of table entries and the entries
// (potentials >= 0; for BAYES, conditional probability tables whose LAST scope
// variable is the child). Tokens may be split over lines in any way.
//
// Index order: in a UAI table the LAST scope variable changes fastest, the
// opposite of pgm's order (factor_graph.hpp). The reader and writer convert;
// scopes keep their file order. A zero potential becomes a log-potential of
// -infinity; negative, NaN and infinite entries are rejected.
//
// Every reader throws pgm::FormatError naming the file, the line and the
// problem. Every writer to a path writes a temporary file and renames it, so
// an existing file survives a failure intact.

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pgm/factor_graph.hpp"

namespace pgm {

enum class UaiModelType {
  kMarkov,  // MARKOV: a product of arbitrary non-negative tables
  kBayes,   // BAYES: conditional probability tables (read as plain tables)
};

struct UaiModel {
  FactorGraph graph;
  UaiModelType type = UaiModelType::kMarkov;
};

/// Reads a model; `name` is used in messages.
UaiModel parse_uai(std::istream& in, const std::string& name);
UaiModel read_uai(const std::filesystem::path& path);

/// Writes `graph` as a MARKOV (or BAYES: only the header differs) model with
/// potentials exp(log-potential) printed exactly (shortest round-trip form).
/// Throws FormatError when a log-potential is above log(DBL_MAX), since its
/// potential cannot be written.
void write_uai(const FactorGraph& graph, std::ostream& out, const std::string& name,
               UaiModelType type = UaiModelType::kMarkov);
void write_uai(const FactorGraph& graph, const std::filesystem::path& path, UaiModelType type = UaiModelType::kMarkov);

/// Reads evidence for `graph`. Accepts the 2014 form `N v1 x1 ... vN xN` and
/// the older form with a leading sample count `1 N v1 x1 ...` (detected from
/// the number of tokens; more than one sample is rejected). An empty file is
/// empty evidence. Variables and labels are checked against `graph` (an
/// unknown variable, a label out of range or a variable observed twice throw
/// FormatError at its line).
Evidence parse_uai_evidence(std::istream& in, const std::string& name, const FactorGraph& graph);
Evidence read_uai_evidence(const std::filesystem::path& path, const FactorGraph& graph);
/// Writes the 2014 form.
void write_uai_evidence(const Evidence& evidence, std::ostream& out);
void write_uai_evidence(const Evidence& evidence, const std::filesystem::path& path);

enum class UaiTask {
  kMar,  // marginals of every variable
  kPr,   // log10 of the partition function (of P(e) with evidence)
  kMap,  // a most probable assignment
};
std::string to_string(UaiTask task);
/// Parses "MAR", "PR" or "MAP" (case-insensitive; "MPE" is read as MAP);
/// throws std::invalid_argument listing them otherwise.
UaiTask parse_uai_task(std::string_view text);

/// A solution file. Only the field of `task` is meaningful.
struct UaiSolution {
  UaiTask task = UaiTask::kMar;
  std::vector<Eigen::ArrayXd> marginals;  // kMar: one distribution per variable
  double log10_z = 0.0;                   // kPr (may be -infinity: Z = 0)
  Assignment assignment;                  // kMap
};

/// Reads a solution file: the task word on its own, then the 2014 body
/// (`N` then per variable `k p1..pk` for MAR, `N x1..xN` for MAP, the
/// log10 value for PR) or the older body with a leading evidence count of 1.
/// Marginal entries must be in [0, 1] (no normalisation check); PR accepts
/// "-inf". When `graph` is given, the variable count and cardinalities must
/// match it.
UaiSolution parse_uai_solution(std::istream& in, const std::string& name, const FactorGraph* graph = nullptr);
UaiSolution read_uai_solution(const std::filesystem::path& path, const FactorGraph* graph = nullptr);

/// Writes the 2014 form; `precision` significant digits for MAR and PR values
/// (0: shortest round-trip form).
void write_uai_solution(const UaiSolution& solution, std::ostream& out, int precision = 0);
void write_uai_solution(const UaiSolution& solution, const std::filesystem::path& path, int precision = 0);

}  // namespace pgm
