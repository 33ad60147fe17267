// KTH desk scene annotations (features/kth_scene.hpp, XML).
#include <sstream>

#include "features/kth_scene.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz::text(data, size));
  try {
    features::parse_kth_scene(in, "fuzz-21-06-13-morning.xml");
  } catch (const features::KthFormatError&) {}
  return 0;
}
