// Uses both installed packages through their umbrella headers: solves a small
// factor graph exactly (pgm), then reads a recording and fills a world model
// (anchoring). Prints lines that run_consumer.cmake checks.
#include <cmath>
#include <cstdio>
#include <exception>
#include <variant>

#include "anchoring/anchoring.hpp"
#include "pgm/pgm.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer RECORDING_DIR\n");
    return 2;
  }
  try {
    std::printf("versions: pgm %s, anchoring %s\n", PGM_VERSION_STRING, ANCHORING_VERSION_STRING);

    // A chain of three binary variables that prefer to agree; the first
    // prefers label 1.
    pgm::FactorGraph graph;
    const pgm::VarIndex first = graph.add_variables(3, 2);
    Eigen::ArrayXd unary(2);
    unary << 0.0, 1.0;
    graph.add_unary(first, unary);
    Eigen::MatrixXd agree(2, 2);
    agree << 0.5, 0.0, 0.0, 0.5;
    graph.add_pairwise(first, first + 1, agree);
    graph.add_pairwise(first + 1, first + 2, agree);
    const pgm::MapResult map = pgm::JunctionTree().solve_map(graph);
    const pgm::MarginalResult exact = pgm::JunctionTree().solve_marginals(graph);
    const pgm::MarginalResult brute = pgm::BruteForce().solve_marginals(graph);
    std::printf("map: %d %d %d\n", map.assignment[0], map.assignment[1], map.assignment[2]);
    const bool same_z = exact.log_z && brute.log_z && std::abs(*exact.log_z - *brute.log_z) < 1e-9;
    std::printf("log Z: junction tree and brute force %s\n", same_z ? "agree" : "differ");

    // The recording: count its items, and add an anchor per fluent line.
    anchoring::RecordingReader reader(argv[1]);
    anchoring::WorldModel world(reader.header().categories);
    int frames = 0;
    int fluents = 0;
    while (auto item = reader.next()) {
      if (std::holds_alternative<anchoring::Frame>(*item)) ++frames;
      if (const auto* fluent = std::get_if<anchoring::FluentLine>(&*item)) {
        ++fluents;
        anchoring::Anchor anchor;
        anchor.position = fluent->box.center;
        anchor.box = fluent->box;
        world.add(anchor, 0);
      }
    }
    std::printf("recording %s: %zu categories, %d frames, %d fluents, %d anchors\n", reader.header().scene.c_str(),
                reader.header().categories.size(), frames, fluents, world.size());
    return same_z ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
