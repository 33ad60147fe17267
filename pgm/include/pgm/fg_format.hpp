#pragma once
// The libDAI factor-graph format (.fg).
//
// Whitespace-separated tokens; a token starting with '#' begins a comment that
// runs to the end of its line. First the number of factors; then per factor:
// the number of variables k, their k labels (non-negative integers), their k
// cardinalities, the number of non-zero entries, and that many
// `index potential` pairs. Entries not listed are zero potentials
// (log-potential -infinity). In the linear index the FIRST listed variable
// changes fastest, as in pgm's own tables, so scopes and tables are kept as
// written.
//
// Labels need not be contiguous: the variables of the graph are the labels
// that occur, in increasing label order (dense index v <-> labels[v]). The
// reader checks that a label has the same cardinality wherever it occurs,
// that no factor lists a label twice, that indices are in range and listed
// once, and that potentials are finite and >= 0; otherwise it throws
// pgm::FormatError naming the file and line.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "pgm/factor_graph.hpp"

namespace pgm {

/// A graph read from a file together with the file's name of each variable.
struct LabelledGraph {
  FactorGraph graph;
  /// labels[v] is the file's label of variable v (for .uai: v itself).
  std::vector<std::int64_t> labels;
};

LabelledGraph parse_fg(std::istream& in, const std::string& name);
LabelledGraph read_fg(const std::filesystem::path& path);

/// Writes `graph` with variable v named labels[v] (distinct, >= 0; an empty
/// span names variable v by v). Only non-zero potentials are listed, in the
/// shortest round-trip form. A variable in no factor is written with a unary
/// factor of ones so that it survives a round trip. Throws FormatError when a
/// log-potential is too large to be written as a potential or when labels
/// are invalid.
void write_fg(const FactorGraph& graph, std::span<const std::int64_t> labels, std::ostream& out,
              const std::string& name);
void write_fg(const FactorGraph& graph, std::span<const std::int64_t> labels, const std::filesystem::path& path);

}  // namespace pgm
