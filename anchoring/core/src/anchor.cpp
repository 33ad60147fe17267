#include "anchoring/anchor.hpp"

#include <stdexcept>

#include "pgm/enum_names.hpp"

namespace anchoring {

namespace {

constexpr pgm::EnumName<AnchorState> kAnchorStateNames[] = {{AnchorState::kTracked, "tracked"},
                                                            {AnchorState::kUntracked, "untracked"}};

}  // namespace

std::string to_string(AnchorState s) { return std::string(pgm::name_of(kAnchorStateNames, s, "untracked")); }

AnchorState parse_anchor_state(std::string_view name) {
  return pgm::parse_name<std::invalid_argument>(kAnchorStateNames, name, "anchor state", pgm::kExpectedFoundMessage);
}

}  // namespace anchoring
