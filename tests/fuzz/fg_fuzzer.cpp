// libDAI .fg model files (pgm/fg_format.hpp): parse, and write back what was read.
#include <sstream>

#include "fuzz_input.hpp"
#include "pgm/fg_format.hpp"
#include "pgm/format_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz::text(data, size));
  try {
    const pgm::LabelledGraph model = pgm::parse_fg(in, "fuzz.fg");
    std::ostringstream out;
    pgm::write_fg(model.graph, model.labels, out, "fuzz.fg");
  } catch (const pgm::FormatError&) {}
  return 0;
}
