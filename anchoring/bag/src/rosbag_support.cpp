#include "anchoring/bag/conventions.hpp"

namespace anchoring::bag {

bool built_with_rosbag() { return true; }

}  // namespace anchoring::bag
