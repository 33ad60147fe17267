// Fluent listings (anchoring/fluent_listing.hpp, YAML, the blackboard's
// import format): parse, and list again what was read.
#include "anchoring/fluent_listing.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto fluents = anchoring::parse_listing(fuzz::text(data, size), "fuzz.yaml");
    anchoring::to_listing(fluents);
  } catch (const anchoring::ListingError&) {}
  return 0;
}
