// Uses the installed ROS bag part on its own (anchoring::bag): the bag
// conventions, which exist whether or not the ROS bag support was built.
#include <cstdio>

#include "anchoring/bag/conventions.hpp"

int main() {
  const long long ns = anchoring::bag::to_nanoseconds(1.25);
  std::printf("bag: stamp %s, %s\n", anchoring::bag::format_stamp(ns).c_str(),
              anchoring::bag::built_with_rosbag() ? "with ROS bags" : "without ROS bags");
  return ns == 1250000000LL ? 0 : 1;
}
