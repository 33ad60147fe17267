// UAI model files (pgm/uai_format.hpp): parse, and write back what was read.
#include <sstream>

#include "fuzz_input.hpp"
#include "pgm/format_error.hpp"
#include "pgm/uai_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz::text(data, size));
  try {
    const pgm::UaiModel model = pgm::parse_uai(in, "fuzz.uai");
    std::ostringstream out;
    pgm::write_uai(model.graph, out, "fuzz.uai", model.type);
  } catch (const pgm::FormatError&) {}
  return 0;
}
