// The frame pipeline's fast path against the test of every pair: the planar
// grid's pairs, the scene graph, the gated association, and a whole run on
// the bundled demo recording with AnchoringOptions::dense_reference.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "anchoring/anchoring_model.hpp"
#include "anchoring/anchoring_system.hpp"
#include "anchoring/assignment.hpp"
#include "anchoring/data_association.hpp"
#include "anchoring/planar_grid.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/run_driver.hpp"
#include "anchoring/scene_graph.hpp"
#include "anchoring/scene_graph_boost.hpp"

namespace anchoring {
namespace {

std::vector<Eigen::Vector3d> random_points(std::mt19937& rng, int n, double side) {
  std::uniform_real_distribution<double> u(-side, side);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(u(rng), u(rng), u(rng));
  // Coincident points and points exactly one radius apart stress the borders.
  if (n > 3) {
    p[1] = p[0];
    p[3] = p[2] + Eigen::Vector3d(0.25, 0.0, 0.0);
  }
  return p;
}

std::vector<std::pair<int, int>> brute_pairs(const std::vector<Eigen::Vector3d>& p, double r) {
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if ((p[i].head<2>() - p[j].head<2>()).squaredNorm() <= r * r)
        out.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  }
  return out;
}

TEST(PlanarGrid, PairsWithinEqualTheTestOfEveryPair) {
  std::mt19937 rng(5);
  PlanarGrid grid;
  std::vector<std::pair<int, int>> pairs;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial * 7 % 150;
    const double side = trial % 3 == 0 ? 0.3 : 3.0;
    auto p = random_points(rng, n, side);
    for (double r : {0.0, 0.05, 0.25, 0.6, 10.0}) {
      pairs_within(p, r, grid, pairs);
      EXPECT_EQ(pairs, brute_pairs(p, r)) << "trial " << trial << " radius " << r;
    }
  }
}

// With cells of radius / reach and the (2 reach + 1)^2 cells around a query,
// the candidates still hold every point within the radius (exactly one
// radius apart included), and a larger reach reads fewer candidates.
TEST(PlanarGrid, CandidatesOfFinerCellsHoldEveryPointWithinTheRadius) {
  std::mt19937 rng(11);
  PlanarGrid grid;
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 5 + trial * 13 % 200;
    auto p = random_points(rng, n, trial % 2 == 0 ? 2.0 : 6.0);
    p.push_back(p.front() + Eigen::Vector3d(0.5, 0.0, 0.0));  // exactly one radius from p[0]
    const double r = 0.5;
    std::size_t read[4] = {0, 0, 0, 0};
    for (int reach : {1, 2, 3}) {
      grid.build(p, r, reach);
      for (std::size_t i = 0; i < p.size(); ++i) {
        std::vector<int> near;
        std::size_t visited = 0;
        grid.for_each_candidate_point(p[i], [&](int j, const Eigen::Vector3d& q) {
          EXPECT_EQ(q, p[static_cast<std::size_t>(j)]);
          ++visited;
          if ((q.head<2>() - p[i].head<2>()).squaredNorm() <= r * r) near.push_back(j);
        });
        EXPECT_EQ(grid.count_candidates(p[i]), visited);
        read[reach] += visited;
        std::sort(near.begin(), near.end());
        std::vector<int> truth;
        for (std::size_t j = 0; j < p.size(); ++j) {
          if ((p[j].head<2>() - p[i].head<2>()).squaredNorm() <= r * r) truth.push_back(static_cast<int>(j));
        }
        ASSERT_EQ(near, truth) << "trial " << trial << " reach " << reach << " point " << i;
      }
    }
    // Where the points fill the finer cells they are used and read fewer
    // candidates; where they do not, the grid keeps cells of one radius.
    EXPECT_LE(read[2], read[1]) << "trial " << trial;
    if (n > 100 && trial % 2 == 0) EXPECT_LT(read[2], read[1]) << "trial " << trial;
  }
}

TEST(PlanarGrid, PointsWithNonFiniteCoordinatesHaveNoPairs) {
  std::vector<Eigen::Vector3d> p{{0, 0, 0},
                                 {std::numeric_limits<double>::quiet_NaN(), 0, 0},
                                 {0.1, 0, 0},
                                 {std::numeric_limits<double>::infinity(), 0, 0}};
  PlanarGrid grid;
  std::vector<std::pair<int, int>> pairs;
  pairs_within(p, 1.0, grid, pairs);
  EXPECT_EQ(pairs, (std::vector<std::pair<int, int>>{{0, 2}}));
}

TEST(PlanarGrid, WithinListsTheNearPointsInOrderFarFromTheOrigin) {
  // Far from the origin the cells are large integers.
  std::vector<Eigen::Vector3d> p{{1e6, 1e6, 0}, {1e6 + 0.25, 1e6, 0}, {1e6 - 0.2, 1e6 + 0.2, 0}, {1e6 + 1, 1e6, 0}};
  PlanarGrid grid;
  grid.build(p, 0.3);
  std::vector<int> near;
  grid.within(p[0], 0.3, near);
  EXPECT_EQ(near, (std::vector<int>{0, 1, 2}));
}

// The scene graph of Section 4.3.2 by the test of every pair.
SceneGraph brute_scene_graph(const std::vector<Eigen::Vector3d>& p, const std::vector<char>& tracked, double r) {
  auto within = [&](int a, int b) {
    return (p[static_cast<std::size_t>(a)].head<2>() - p[static_cast<std::size_t>(b)].head<2>()).squaredNorm() <= r * r;
  };
  SceneGraph sg;
  std::vector<char> in(p.size(), 0);
  for (std::size_t a = 0; a < p.size(); ++a) {
    if (tracked[a]) {
      in[a] = 1;
      sg.anchor_of_node.push_back(static_cast<int>(a));
    }
  }
  for (std::size_t h = 0; h < sg.anchor_of_node.size(); ++h) {
    for (std::size_t a = 0; a < p.size(); ++a) {
      if (!in[a] && within(static_cast<int>(a), sg.anchor_of_node[h])) {
        in[a] = 1;
        sg.anchor_of_node.push_back(static_cast<int>(a));
      }
    }
  }
  for (int i = 0; i < sg.num_nodes(); ++i) {
    for (int j = i + 1; j < sg.num_nodes(); ++j) {
      if (within(sg.anchor_of_node[static_cast<std::size_t>(i)], sg.anchor_of_node[static_cast<std::size_t>(j)])) {
        sg.edges.emplace_back(i, j);
      }
    }
  }
  return sg;
}

TEST(SceneGraphBuilder, EqualsTheTestOfEveryPairAcrossRebuilds) {
  std::mt19937 rng(9);
  SceneGraphBuilder builder;
  SceneGraph sg;
  std::bernoulli_distribution coin(0.4);
  for (int trial = 0; trial < 80; ++trial) {
    const int n = trial * 11 % 120;
    auto p = random_points(rng, n, trial % 2 ? 1.0 : 4.0);
    std::vector<char> tracked(static_cast<std::size_t>(n));
    for (auto& t : tracked) t = coin(rng) ? 1 : 0;
    SceneGraphOptions o;
    o.context_range = trial % 5 == 0 ? 0.0 : 0.6;
    builder.build(p, tracked, o, sg);
    const SceneGraph expected = brute_scene_graph(p, tracked, o.context_range);
    EXPECT_EQ(sg.anchor_of_node, expected.anchor_of_node) << "trial " << trial;
    EXPECT_EQ(sg.edges, expected.edges) << "trial " << trial;
  }
}

TEST(SceneGraphBuilder, BoostFormHasTheSameEdges) {
  std::mt19937 rng(2);
  auto p = random_points(rng, 30, 1.0);
  const SceneGraph sg = build_scene_graph(p, std::vector<bool>(30, true), {});
  const SceneGraphStructure g = to_boost_graph(sg);
  EXPECT_EQ(boost::num_vertices(g), 30u);
  EXPECT_EQ(static_cast<int>(boost::num_edges(g)), sg.num_edges());
}

// Brute force over every assignment of objects to distinct gated anchors (or
// none): the least summed (s - threshold) over the accepted pairs.
double best_margin(int n, int m, const std::vector<GatedPair>& pairs, double t) {
  std::vector<std::vector<double>> s(static_cast<std::size_t>(n),
                                     std::vector<double>(static_cast<std::size_t>(m), NAN));
  for (const auto& p : pairs) s[static_cast<std::size_t>(p.object)][static_cast<std::size_t>(p.anchor)] = p.similarity;
  double best = 0.0;
  std::vector<char> used(static_cast<std::size_t>(m), 0);
  auto rec = [&](auto&& self, int i, double sum) -> void {
    if (i == n) {
      best = std::min(best, sum);
      return;
    }
    self(self, i + 1, sum);
    for (int j = 0; j < m; ++j) {
      const double v = s[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      if (used[static_cast<std::size_t>(j)] || std::isnan(v) || !(v < t)) continue;
      used[static_cast<std::size_t>(j)] = 1;
      self(self, i + 1, sum + (v - t));
      used[static_cast<std::size_t>(j)] = 0;
    }
  };
  rec(rec, 0, 0.0);
  return best;
}

// The accepted pairs' summed margin, after checking that they are gated
// pairs on distinct anchors with their similarities.
double accepted_margin(const AssociationResult& r, const std::vector<GatedPair>& pairs, double t) {
  double sum = 0.0;
  std::vector<int> seen;
  for (std::size_t i = 0; i < r.anchor_of_object.size(); ++i) {
    const int proposed = r.proposed_anchor_of_object[i];
    if (proposed < 0) {
      EXPECT_EQ(r.anchor_of_object[i], -1);
      EXPECT_TRUE(std::isnan(r.similarity_of_object[i]));
      continue;
    }
    const auto it = std::find_if(pairs.begin(), pairs.end(), [&](const GatedPair& p) {
      return p.object == static_cast<int>(i) && p.anchor == proposed;
    });
    EXPECT_NE(it, pairs.end()) << "an ungated pair was proposed";
    if (it == pairs.end()) continue;
    EXPECT_EQ(r.similarity_of_object[i], it->similarity);
    EXPECT_EQ(r.anchor_of_object[i], it->similarity < t ? proposed : -1);
    if (r.anchor_of_object[i] < 0) continue;
    seen.push_back(proposed);
    sum += it->similarity - t;
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end()) << "an anchor taken twice";
  return sum;
}

TEST(AssociateGated, AcceptsThePairsOfLargestSummedMargin) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> sim(-2.0, 2.0);
  std::bernoulli_distribution gate(0.4);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 6;
    const int m = 1 + (trial / 6) % 6;
    std::vector<GatedPair> pairs;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < m; ++j) {
        if (gate(rng)) pairs.push_back({i, j, sim(rng)});
      }
    }
    std::shuffle(pairs.begin(), pairs.end(), rng);
    const AssociationOptions o{AssociationMethod::kHungarian, trial % 2 ? 0.3 : -0.5};
    const double best = best_margin(n, m, pairs, o.threshold);
    EXPECT_NEAR(accepted_margin(associate_gated(n, m, pairs, o), pairs, o.threshold), best, 1e-9) << "trial " << trial;
    EXPECT_NEAR(accepted_margin(associate_gated_dense(n, m, pairs, o), pairs, o.threshold), best, 1e-9)
        << "trial " << trial;
  }
}

TEST(AssociateGated, ComponentsGiveTheDenseAnswerOnLargerProblems) {
  // Objects and anchors scattered on a line, gated within a distance: many
  // components, whose split must not change the optimum.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> pos(0.0, 20.0), noise(-0.5, 0.5);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> x(40), y(35);
    for (auto& v : x) v = pos(rng);
    for (auto& v : y) v = pos(rng);
    std::vector<GatedPair> pairs;
    for (int i = 0; i < 40; ++i) {
      for (int j = 0; j < 35; ++j) {
        const double d = std::abs(x[static_cast<std::size_t>(i)] - y[static_cast<std::size_t>(j)]);
        if (d < 1.0) pairs.push_back({i, j, d - 0.5 + noise(rng)});
      }
    }
    const AssociationOptions o{AssociationMethod::kHungarian, 0.3};
    const double split = accepted_margin(associate_gated(40, 35, pairs, o), pairs, o.threshold);
    const double dense = accepted_margin(associate_gated_dense(40, 35, pairs, o), pairs, o.threshold);
    EXPECT_NEAR(split, dense, 1e-9) << "trial " << trial;
  }
}

TEST(AssociateGated, NearestNeighbourTakesTheMostSimilarFreeGatedAnchor) {
  // Object 0 prefers anchor 1 (accepted); object 1 then has anchor 0 only,
  // rejected, which leaves it free; object 2 takes it.
  const std::vector<GatedPair> pairs{{0, 0, -0.2}, {0, 1, -0.9}, {1, 1, -1.0}, {1, 0, 0.5}, {2, 0, -0.1}};
  const AssociationResult r = associate_gated(3, 2, pairs, {AssociationMethod::kNearestNeighbour, 0.0});
  EXPECT_EQ(r.anchor_of_object, (std::vector<int>{1, -1, 0}));
  EXPECT_EQ(r.proposed_anchor_of_object, (std::vector<int>{1, 0, 0}));
}

TEST(AssociateGated, RejectsBadPairs) {
  const std::vector<GatedPair> out_of_range{{0, 3, 0.0}};
  EXPECT_THROW(associate_gated(1, 2, out_of_range), std::invalid_argument);
  const std::vector<GatedPair> twice{{0, 1, 0.0}, {0, 1, 0.5}};
  EXPECT_THROW(associate_gated(1, 2, twice), std::invalid_argument);
  const std::vector<GatedPair> nan{{0, 1, std::numeric_limits<double>::quiet_NaN()}};
  EXPECT_THROW(associate_gated(1, 2, nan), AssignmentError);
}

// Everything a frame decides, as text: the events, then per detection its
// anchor, category, probability and distribution. `proposals` collects the
// proposal of each Discover (anchor id, similarity), compared apart: where
// an object's pairs are all rejected, which one the assignment proposes is
// a tie that the split into components may break differently.
std::string frame_text(const FrameResult& r, const std::vector<std::string>& categories,
                       std::vector<std::pair<AnchorId, double>>& proposals) {
  std::string out;
  for (const Event& e : r.events) {
    nlohmann::json j = to_json(e, categories);
    if (e.kind == EventKind::kDiscover) {
      proposals.emplace_back(e.proposed_anchor, e.similarity);
      j.erase("proposed_anchor");
      j.erase("similarity");
    }
    out += j.dump() + "\n";
  }
  for (std::size_t i = 0; i < r.anchor_of_detection.size(); ++i) {
    out += std::to_string(r.anchor_of_detection[i]) + " " + std::to_string(r.category_of_detection[i]) + " " +
           std::to_string(r.probability_of_detection[i]);
    for (Eigen::Index l = 0; l < r.distribution_of_detection[i].size(); ++l) {
      out += " " + std::to_string(r.distribution_of_detection[i][l]);
    }
    out += "\n";
  }
  out += std::to_string(r.scene_graph_nodes) + " " + std::to_string(r.scene_graph_edges) + " " +
         std::to_string(r.map_energy) + "\n";
  return out;
}

struct DemoRun {
  std::vector<std::string> frames;
  std::vector<std::pair<AnchorId, double>> proposals;
};

DemoRun run_demo(bool dense_reference, bool joint) {
  const std::filesystem::path demo = std::filesystem::path(CA_SOURCE_DIR) / "data/demo";
  const AnchoringModel model = read_anchoring_model(demo / "model.json");
  RecordingReader reader(demo / "recording");
  AnchoringOptions o;
  o.dense_reference = dense_reference;
  o.joint_recognition = joint;
  AnchoringSystem system(model, o, reader.header().camera);
  DemoRun run;
  CallbackObserver observer([&](std::int64_t, const Frame&, const FrameResult& r, const AnchoringSystem& s) {
    run.frames.push_back(frame_text(r, s.world().categories(), run.proposals));
  });
  RunObserver* observers[] = {&observer};
  RunDriverOptions driver;
#ifndef CA_HAVE_PCL
  driver.load_clouds = false;
#endif
  run_recording(reader, system, observers, driver);
  run.frames.push_back(to_json(system.world()).dump());
  return run;
}

TEST(FramePath, DemoRecordingGivesTheSameEventsAndLabelsAsTheReference) {
  for (bool joint : {true, false}) {
    const DemoRun fast = run_demo(false, joint);
    const DemoRun reference = run_demo(true, joint);
    ASSERT_EQ(fast.frames.size(), reference.frames.size());
    ASSERT_GT(fast.frames.size(), 10u);
    for (std::size_t f = 0; f < fast.frames.size(); ++f) {
      ASSERT_EQ(fast.frames[f], reference.frames[f]) << "frame " << f << (joint ? " (CRF)" : " (local)");
    }
    // An accepted proposal is in the events; a rejected one is a tie among
    // the object's rejected pairs (any of them costs the threshold).
    ASSERT_EQ(fast.proposals.size(), reference.proposals.size());
    const double t = AnchoringOptions{}.association.threshold;
    for (std::size_t k = 0; k < fast.proposals.size(); ++k) {
      EXPECT_FALSE(fast.proposals[k].second < t) << "discover " << k << " had an acceptable proposal";
      EXPECT_FALSE(reference.proposals[k].second < t) << "discover " << k << " had an acceptable proposal";
    }
  }
}

// A crowded room: 150 objects at 14 per square metre (each has some 40
// anchors within the gating radius, so the frame sorts long candidate
// lists), tracked, then all under new track ids, then half of them under new
// ids again while the rest are missing. The fast path against the reference.
TEST(FramePath, CrowdedRoomGivesTheSameEventsAndLabelsAsTheReference) {
  const std::filesystem::path demo = std::filesystem::path(CA_SOURCE_DIR) / "data/demo";
  const AnchoringModel model = read_anchoring_model(demo / "model.json");
  const int n = 150;
  const double w = 1.6 * std::sqrt(n / 20.0), h = 0.9 * std::sqrt(n / 20.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.05, w - 0.05), uy(0.05, h - 0.05), uc(0.0, 1.0);
  std::vector<Detection> objects;
  for (int i = 0; i < n; ++i) {
    Detection d;
    d.box.center = {ux(rng), uy(rng), 0.8};
    d.box.size = {0.08, 0.1, 0.1};
    d.confidences.resize(model.categories.size());
    double sum = 0.0;
    for (double& c : d.confidences) sum += (c = uc(rng));
    for (double& c : d.confidences) c /= sum;
    d.track_id = i;
    objects.push_back(d);
  }
  auto frame = [&](double stamp, const std::vector<Detection>& dets) {
    Frame f;
    f.stamp = stamp;
    f.table = features::Table::from_polygon({{0, 0}, {w, 0}, {w, h}, {0, h}}, 0.75);
    f.detections = dets;
    return f;
  };
  std::vector<std::vector<Detection>> frames{objects};
  std::vector<Detection> renamed = objects;
  for (Detection& d : renamed) *d.track_id += n;
  frames.push_back(renamed);
  std::vector<Detection> half;
  for (std::size_t i = 0; i < renamed.size(); i += 2) {
    half.push_back(renamed[i]);
    *half.back().track_id += n;
  }
  frames.push_back(half);
  for (bool joint : {true, false}) {
    std::vector<std::string> text[2];
    std::vector<std::pair<AnchorId, double>> proposals[2];
    for (int dense = 0; dense < 2; ++dense) {
      AnchoringOptions o;
      o.dense_reference = dense == 1;
      o.joint_recognition = joint;
      AnchoringSystem system(model, o);
      for (std::size_t f = 0; f < frames.size(); ++f) {
        const FrameResult r = system.process(frame(0.5 * static_cast<double>(f), frames[f]));
        text[dense].push_back(frame_text(r, system.world().categories(), proposals[dense]));
      }
      text[dense].push_back(to_json(system.world()).dump());
    }
    ASSERT_EQ(text[0].size(), text[1].size());
    for (std::size_t f = 0; f < text[0].size(); ++f) {
      EXPECT_EQ(text[0][f], text[1][f]) << "frame " << f << (joint ? " (CRF)" : " (local)");
    }
    EXPECT_EQ(proposals[0].size(), proposals[1].size());
  }
}

}  // namespace
}  // namespace anchoring

namespace anchoring {
namespace {

// The drift vote by the test of every pair and every offset (the definition
// in data_association.hpp), against the grid's.
std::optional<OffsetEstimate> brute_offset(const std::vector<Eigen::Vector3d>& objects, const std::vector<int>& oc,
                                           const std::vector<Eigen::Vector3d>& anchors, const std::vector<int>& ac,
                                           const OffsetOptions& o) {
  struct Pair {
    std::size_t object;
    Eigen::Vector2d offset;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    for (std::size_t j = 0; j < anchors.size(); ++j) {
      if (oc[i] >= 0 && ac[j] >= 0 && oc[i] != ac[j]) continue;
      const Eigen::Vector2d d = (anchors[j] - objects[i]).head<2>();
      if (d.squaredNorm() <= o.max_offset * o.max_offset) pairs.push_back({i, d});
    }
  }
  if (objects.size() < static_cast<std::size_t>(o.min_support) || anchors.empty()) return std::nullopt;
  auto support = [&](const Eigen::Vector2d& t) {
    std::vector<char> seen(objects.size(), 0);
    int count = 0;
    for (const Pair& p : pairs) {
      if (!seen[p.object] && (p.offset - t).squaredNorm() <= o.tolerance * o.tolerance) {
        seen[p.object] = 1;
        ++count;
      }
    }
    return count;
  };
  const int without = support(Eigen::Vector2d::Zero());
  int best = -1;
  std::size_t best_pair = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int s = support(pairs[k].offset);
    if (s > best) {
      best = s;
      best_pair = k;
    }
  }
  if (best < o.min_support || best <= without) return std::nullopt;
  std::vector<double> closest(objects.size(), std::numeric_limits<double>::infinity());
  std::vector<Eigen::Vector2d> chosen(objects.size(), Eigen::Vector2d::Zero());
  for (const Pair& p : pairs) {
    const double d2 = (p.offset - pairs[best_pair].offset).squaredNorm();
    if (d2 <= o.tolerance * o.tolerance && d2 < closest[p.object]) {
      closest[p.object] = d2;
      chosen[p.object] = p.offset;
    }
  }
  OffsetEstimate e;
  int used = 0;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (std::isfinite(closest[i])) {
      e.offset += chosen[i];
      ++used;
    }
  }
  e.offset /= used;
  e.support = best;
  e.support_without = without;
  return e;
}

TEST(DriftEstimate, EqualsTheVoteOverEveryPair) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> pos(0.0, 2.0), jitter(-0.01, 0.01), shift(-0.2, 0.2);
  std::uniform_int_distribution<int> cls(-1, 3);
  const OffsetOptions o;
  int found = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 1 + trial % 40;
    std::vector<Eigen::Vector3d> anchors, objects;
    std::vector<int> ac, oc;
    const Eigen::Vector3d t(shift(rng), shift(rng), 0.0);
    for (int i = 0; i < n; ++i) {
      anchors.emplace_back(pos(rng), pos(rng), 0.8);
      ac.push_back(cls(rng));
      // Most objects are anchors seen shifted by a common offset (some
      // exactly, so that many pairs share one offset); the rest are new.
      if (i % 4 != 3) {
        const Eigen::Vector3d noise =
            trial % 3 == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(jitter(rng), jitter(rng), 0);
        objects.push_back(anchors.back() - t + noise);
        oc.push_back(trial % 2 ? ac.back() : cls(rng));
      } else {
        objects.emplace_back(pos(rng), pos(rng), 0.8);
        oc.push_back(cls(rng));
      }
    }
    const auto fast = estimate_common_offset(objects, oc, anchors, ac, o);
    const auto brute = brute_offset(objects, oc, anchors, ac, o);
    ASSERT_EQ(fast.has_value(), brute.has_value()) << "trial " << trial;
    if (!fast) continue;
    ++found;
    EXPECT_EQ(fast->offset, brute->offset) << "trial " << trial;
    EXPECT_EQ(fast->support, brute->support);
    EXPECT_EQ(fast->support_without, brute->support_without);
  }
  EXPECT_GT(found, 40);
}

}  // namespace
}  // namespace anchoring
