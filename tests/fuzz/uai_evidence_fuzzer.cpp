// UAI evidence files (pgm/uai_format.hpp) against a fixed model of five
// variables with cardinalities 2, 3, 1, 4 and 2.
#include <sstream>

#include "fuzz_input.hpp"
#include "pgm/factor_graph.hpp"
#include "pgm/format_error.hpp"
#include "pgm/uai_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pgm::FactorGraph graph;
  for (int k : {2, 3, 1, 4, 2}) graph.add_variable(k);
  std::istringstream in(fuzz::text(data, size));
  try {
    pgm::parse_uai_evidence(in, "fuzz.evid", graph);
  } catch (const pgm::FormatError&) {}
  return 0;
}
