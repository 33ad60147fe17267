// CRF dataset files (pgm/crf_dataset.hpp): parse, and format again what was read.
#include "fuzz_input.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/format_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const pgm::CrfDataset ds = pgm::parse_crf_dataset(fuzz::text(data, size), "fuzz.crfd");
    pgm::format_crf_dataset(ds);
  } catch (const pgm::FormatError&) {}
  return 0;
}
