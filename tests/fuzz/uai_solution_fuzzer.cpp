// UAI solution files (pgm/uai_format.hpp), without a model and against a
// fixed model of five variables; what was read is written back.
#include <sstream>

#include "fuzz_input.hpp"
#include "pgm/factor_graph.hpp"
#include "pgm/format_error.hpp"
#include "pgm/uai_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pgm::FactorGraph graph;
  for (int k : {2, 3, 1, 4, 2}) graph.add_variable(k);
  const std::string bytes = fuzz::text(data, size);
  const pgm::FactorGraph* const models[] = {nullptr, &graph};
  for (const pgm::FactorGraph* g : models) {
    std::istringstream in(bytes);
    try {
      const pgm::UaiSolution s = pgm::parse_uai_solution(in, "fuzz.MAR", g);
      std::ostringstream out;
      pgm::write_uai_solution(s, out);
    } catch (const pgm::FormatError&) {}
  }
  return 0;
}
