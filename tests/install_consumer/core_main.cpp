// Links anchoring::core alone: a world model and an assignment solve, no
// recording, blackboard or drawing.
#include <cstdio>
#include <vector>

#include "anchoring/assignment.hpp"
#include "anchoring/version.hpp"
#include "anchoring/world_model.hpp"

int main() {
  anchoring::WorldModel world({"mug", "fork"});
  world.add(anchoring::Anchor{}, 0);
  world.add(anchoring::Anchor{}, 1);
  Eigen::MatrixXd cost(2, 2);
  cost << 1.0, 0.1, 0.2, 1.0;
  const std::vector<int> of_row = anchoring::solve_assignment(cost).column_of_row;
  std::printf("core %s: anchors %s %s, assignment %d %d\n", ANCHORING_VERSION_STRING, world[0].symbol.c_str(),
              world[1].symbol.c_str(), of_row[0], of_row[1]);
  return 0;
}
