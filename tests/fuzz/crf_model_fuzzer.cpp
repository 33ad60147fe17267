// CRF model files (pgm/crf_model_io.hpp, JSON): parse, and format again what was read.
#include "fuzz_input.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/format_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const pgm::CrfModelFile file = pgm::parse_crf_model(fuzz::text(data, size), "fuzz.json");
    pgm::format_crf_model(file.model, file.training);
  } catch (const pgm::FormatError&) {}
  return 0;
}
