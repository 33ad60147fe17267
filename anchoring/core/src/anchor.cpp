#include "anchoring/anchor.hpp"

#include <stdexcept>

namespace anchoring {

std::string to_string(AnchorState s) { return s == AnchorState::kTracked ? "tracked" : "untracked"; }

AnchorState parse_anchor_state(std::string_view name) {
  if (name == "tracked") return AnchorState::kTracked;
  if (name == "untracked") return AnchorState::kUntracked;
  throw std::invalid_argument("anchor state: expected \"tracked\" or \"untracked\", found \"" + std::string(name) +
                              "\"");
}

}  // namespace anchoring
