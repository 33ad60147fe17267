#include "anchoring/anchoring_system.hpp"

#include <cmath>
#include <initializer_list>

#include <gtest/gtest.h>

#include "anchoring/scene_features.hpp"

namespace anchoring {
namespace {

const std::vector<std::string> kCategories{"mug", "fork", "dish"};
constexpr int kMug = 0, kFork = 1, kDish = 2;

// s(x, a) = (distance + |c_x - c_a| - 0.3) / sqrt(2): "same" below 0.3 combined.
AnchoringModel hand_built_model() {
  AnchoringModel m;
  m.categories = kCategories;
  m.crf = make_crf_model(kCategories, pgm::UnaryMode::kConfidencePrior);  // zero weights: log c
  const double r = 1.0 / std::sqrt(2.0);
  m.similarity = SimilarityModel(features::SimilarityFeatureSet::kA, 3, {0.0, 0.0}, {1.0, 1.0}, {r, r}, -0.3 * r);
  m.context_range = 0.6;
  return m;
}

Detection detection(std::optional<TrackId> track, Eigen::Vector3d center, std::vector<double> conf) {
  Detection d;
  d.track_id = track;
  d.box.center = center;
  d.box.size = Eigen::Vector3d(0.1, 0.1, 0.1);
  d.confidences = std::move(conf);
  return d;
}

Frame frame(double stamp, std::vector<Detection> dets) {
  Frame f;
  f.stamp = stamp;
  f.detections = std::move(dets);
  f.table = features::Table::from_polygon({{0, -1}, {2, -1}, {2, 1}, {0, 1}}, 0.75);
  return f;
}

int count(const FrameResult& r, EventKind k) {
  int n = 0;
  for (const auto& e : r.events) n += e.kind == k;
  return n;
}

const Event* first(const FrameResult& r, EventKind k) {
  for (const auto& e : r.events)
    if (e.kind == k) return &e;
  return nullptr;
}

const std::vector<double> kMugConf{0.8, 0.1, 0.1};

// The paper's life cycle: Lose on the first frame without the track id.
AnchoringOptions lose_at_once() {
  AnchoringOptions o;
  o.lose_after_missed_frames = 1;
  return o;
}

TEST(AnchoringSystem, DiscoverThenTrackThenLose) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model, lose_at_once());
  FrameResult r = sys.process(frame(1.0, {detection(7, {1.0, 0.0, 0.8}, kMugConf)}));
  ASSERT_EQ(count(r, EventKind::kDiscover), 1);
  EXPECT_EQ(first(r, EventKind::kDiscover)->candidates, 0);
  ASSERT_EQ(sys.world().size(), 1);
  EXPECT_EQ(sys.world()[0].symbol, "mug1");
  EXPECT_TRUE(sys.world()[0].tracked());
  EXPECT_EQ(sys.world()[0].track_id, 7);
  EXPECT_EQ(sys.world()[0].category, kMug);  // joint recognition relabelled it
  EXPECT_EQ(count(r, EventKind::kRelabel), 1);

  r = sys.process(frame(2.0, {detection(7, {1.02, 0.0, 0.8}, kMugConf)}));
  EXPECT_EQ(count(r, EventKind::kTrack), 1);
  EXPECT_EQ(count(r, EventKind::kDiscover), 0);
  EXPECT_NEAR(sys.world()[0].position.x(), 1.02, 1e-12);
  EXPECT_DOUBLE_EQ(sys.world()[0].last_seen, 2.0);

  r = sys.process(frame(3.0, {}));
  EXPECT_EQ(count(r, EventKind::kLose), 1);
  EXPECT_FALSE(sys.world()[0].tracked());
  EXPECT_FALSE(sys.world()[0].track_id.has_value());
  EXPECT_EQ(sys.world()[0].last_track_id, 7);
}

TEST(AnchoringSystem, ReacquiresASimilarObjectUnderANewTrackId) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model);
  sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf)}));
  sys.process(frame(2.0, {}));
  const AnchorId id = sys.world()[0].id;
  const FrameResult r = sys.process(frame(3.0, {detection(2, {1.05, 0.02, 0.8}, {0.7, 0.2, 0.1})}));
  const Event* e = first(r, EventKind::kReacquire);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->anchor, id);
  EXPECT_LT(e->similarity, 0.0);
  EXPECT_EQ(e->candidates, 1);
  EXPECT_EQ(sys.world().size(), 1);
  EXPECT_EQ(sys.world()[0].track_id, 2);
  EXPECT_EQ(r.anchor_of_detection[0], id);
}

TEST(AnchoringSystem, DiscoversWhenTheAssignedAnchorIsTooDissimilar) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model);
  sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf)}));
  sys.process(frame(2.0, {}));
  // Same place, a different-looking object: s >= 0.
  const FrameResult r = sys.process(frame(3.0, {detection(2, {1.0, 0.0, 0.8}, {0.1, 0.1, 0.8})}));
  const Event* e = first(r, EventKind::kDiscover);
  ASSERT_NE(e, nullptr);
  EXPECT_GE(e->similarity, 0.0);
  EXPECT_EQ(e->proposed_anchor, sys.world()[0].id);
  EXPECT_EQ(sys.world().size(), 2);
  EXPECT_EQ(sys.world()[1].symbol, "dish1");
}

TEST(AnchoringSystem, GatingRegionExcludesFarAnchors) {
  const AnchoringModel model = hand_built_model();
  AnchoringOptions o;
  o.gating_radius = 0.5;
  AnchoringSystem sys(model, o);
  sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf)}));
  sys.process(frame(2.0, {}));
  const FrameResult r = sys.process(frame(3.0, {detection(2, {1.0, 0.9, 0.8}, kMugConf)}));
  const Event* e = first(r, EventKind::kDiscover);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->candidates, 0);
  EXPECT_TRUE(std::isnan(e->similarity));
}

TEST(AnchoringSystem, AssociatesTwoObjectsOptimally) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model);
  sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf), detection(2, {1.15, 0.0, 0.8}, kMugConf)}));
  sys.process(frame(2.0, {}));
  const AnchorId a = sys.world()[0].id, b = sys.world()[1].id;
  // x0 is nearest to b, but the jointly best assignment gives it a.
  const Frame third = frame(3.0, {detection(3, {1.08, 0.0, 0.8}, kMugConf), detection(4, {1.12, 0.0, 0.8}, kMugConf)});
  const FrameResult r = sys.process(third);
  EXPECT_EQ(count(r, EventKind::kReacquire), 2);
  EXPECT_EQ(r.anchor_of_detection[0], a);
  EXPECT_EQ(r.anchor_of_detection[1], b);
  // The nearest-neighbour baseline takes b for x0 (Fig. 6).
  AnchoringOptions nn;
  nn.association.method = AssociationMethod::kNearestNeighbour;
  AnchoringSystem greedy(model, nn);
  greedy.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf), detection(2, {1.15, 0.0, 0.8}, kMugConf)}));
  greedy.process(frame(2.0, {}));
  const FrameResult g = greedy.process(third);
  EXPECT_EQ(g.anchor_of_detection[0], greedy.world()[1].id);
  EXPECT_EQ(g.anchor_of_detection[1], greedy.world()[0].id);
}

TEST(AnchoringSystem, WithoutTrackIdsEveryFrameLosesAndReacquires) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model);
  FrameResult r = sys.process(frame(1.0, {detection(std::nullopt, {1.0, 0.0, 0.8}, kMugConf)}));
  EXPECT_EQ(count(r, EventKind::kDiscover), 1);
  for (int t = 2; t <= 5; ++t) {
    r = sys.process(frame(t, {detection(std::nullopt, {1.0 + 0.01 * t, 0.0, 0.8}, kMugConf)}));
    EXPECT_EQ(count(r, EventKind::kLose), 1);
    EXPECT_EQ(count(r, EventKind::kReacquire), 1);
    EXPECT_EQ(count(r, EventKind::kDiscover), 0);
  }
  EXPECT_EQ(sys.world().size(), 1);
  // Without tracks the anchor's whole life is one "track" for the vote.
  EXPECT_EQ(sys.world()[0].track_frames, 5);
  EXPECT_EQ(sys.world()[0].track_category, kMug);
}

TEST(AnchoringSystem, IgnoringTrackIdsBehavesLikeARecogniserWithout) {
  const AnchoringModel model = hand_built_model();
  AnchoringOptions o;
  o.use_track_ids = false;
  AnchoringSystem sys(model, o);
  sys.process(frame(1.0, {detection(5, {1.0, 0.0, 0.8}, kMugConf)}));
  const FrameResult r = sys.process(frame(2.0, {detection(5, {1.0, 0.0, 0.8}, kMugConf)}));
  EXPECT_EQ(count(r, EventKind::kTrack), 0);
  EXPECT_EQ(count(r, EventKind::kReacquire), 1);
}

TEST(AnchoringSystem, FindCreatesAnUntrackedAnchorThatADetectionReacquires) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model);
  FluentLine f;
  f.name = "mug7";
  f.category = "mug";
  f.box.center = {1.0, 0.0, 0.8};
  f.box.size = {0.1, 0.1, 0.1};
  const auto found = sys.find(f);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].kind, EventKind::kFind);
  EXPECT_FALSE(sys.world()[0].tracked());
  EXPECT_TRUE(sys.find(f).empty());  // already anchored
  const FrameResult r = sys.process(frame(1.0, {detection(3, {1.02, 0.0, 0.8}, {0.9, 0.05, 0.05})}));
  ASSERT_EQ(count(r, EventKind::kReacquire), 1);
  EXPECT_EQ(sys.world().size(), 1);
  EXPECT_EQ(sys.world()[0].symbol, "mug7");
  EXPECT_TRUE(sys.world()[0].tracked());
}

// A camera at the map origin looking along +x (optical z = map x).
CameraPose looking_along_x() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  CameraPose p;
  p.orientation = Eigen::Quaterniond(r);
  return p;
}

// A 64 x 48 camera (640 x 480 intrinsics scaled by 0.1).
CameraIntrinsics small_camera() {
  CameraIntrinsics k;
  k.width = 64;
  k.height = 48;
  k.fx = k.fy = 52.5;
  k.cx = 31.5;
  k.cy = 23.5;
  return k;
}

TEST(AnchoringSystem, DestroysAnUntrackedAnchorWhosePlaceIsSeenEmpty) {
  const AnchoringModel model = hand_built_model();
  const CameraIntrinsics k = small_camera();
  AnchoringOptions o = lose_at_once();
  o.removed_object.min_points = 3;  // the 0.1 m box covers about 4 x 4 pixels of this small camera
  AnchoringSystem sys(model, o, k);
  sys.process(frame(1.0, {detection(1, {1.5, 0.0, 0.0}, kMugConf)}));
  Frame f = frame(2.0, {});
  f.camera_pose = looking_along_x();
  // A wall 1.5 m ahead (through the box): the object may be there.
  features::OrganizedCloud wall(k.width, k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      wall.at(u, v) = Eigen::Vector3f((u - k.cx) / k.fx * 1.5, (v - k.cy) / k.fy * 1.5, 1.5);
  FrameResult r = sys.process(f, &wall);
  EXPECT_EQ(count(r, EventKind::kLose), 1);
  EXPECT_EQ(count(r, EventKind::kDestroy), 0);
  EXPECT_EQ(r.removal_checks, 1);
  // Without a cloud nothing is checked.
  f.stamp = 3.0;
  r = sys.process(f, nullptr);
  EXPECT_EQ(r.removal_checks, 0);
  // Nothing measured in front of or inside the box: removed, destroyed on the
  // second such view in a row (removal_confirmations = 2).
  features::OrganizedCloud empty(k.width, k.height);
  f.stamp = 4.0;
  r = sys.process(f, &empty);
  EXPECT_EQ(count(r, EventKind::kDestroy), 0);
  EXPECT_EQ(sys.world()[0].removal_evidence, 1);
  // Seen present again in between: the count starts over.
  f.stamp = 5.0;
  r = sys.process(f, &wall);
  EXPECT_EQ(sys.world()[0].removal_evidence, 0);
  f.stamp = 6.0;
  r = sys.process(f, &empty);
  EXPECT_EQ(count(r, EventKind::kDestroy), 0);
  f.stamp = 7.0;
  r = sys.process(f, &empty);
  ASSERT_EQ(count(r, EventKind::kDestroy), 1);
  EXPECT_EQ(first(r, EventKind::kDestroy)->points_inside, 0);
  EXPECT_EQ(first(r, EventKind::kDestroy)->removal_threshold, 3);
  EXPECT_EQ(sys.world().size(), 0);
}

TEST(AnchoringSystem, OneEmptyViewDestroysWithOneConfirmation) {
  const AnchoringModel model = hand_built_model();
  const CameraIntrinsics k = small_camera();
  AnchoringOptions o = lose_at_once();
  o.removed_object.min_points = 3;
  o.removal_confirmations = 1;  // Algorithm 2 as the paper runs it
  AnchoringSystem sys(model, o, k);
  sys.process(frame(1.0, {detection(1, {1.5, 0.0, 0.0}, kMugConf)}));
  Frame f = frame(2.0, {});
  f.camera_pose = looking_along_x();
  features::OrganizedCloud empty(k.width, k.height);
  const FrameResult r = sys.process(f, &empty);
  EXPECT_EQ(count(r, EventKind::kLose), 1);
  EXPECT_EQ(count(r, EventKind::kDestroy), 1);
  EXPECT_EQ(sys.world().size(), 0);
}

TEST(AnchoringSystem, RejectsZeroRemovalConfirmations) {
  AnchoringOptions o;
  o.removal_confirmations = 0;
  EXPECT_THROW(o.validate(), pgm::OptionsError);
}

TEST(AnchoringSystem, DoesNotDestroyAnAnchorOutOfView) {
  const AnchoringModel model = hand_built_model();
  const CameraIntrinsics k = small_camera();
  AnchoringSystem sys(model, {}, k);
  sys.process(frame(1.0, {detection(1, {-1.5, 0.0, 0.0}, kMugConf)}));  // behind the camera
  Frame f = frame(2.0, {});
  f.camera_pose = looking_along_x();
  features::OrganizedCloud empty(k.width, k.height);
  const FrameResult r = sys.process(f, &empty);
  EXPECT_EQ(count(r, EventKind::kDestroy), 0);
  EXPECT_EQ(sys.world().size(), 1);
}

// Context: a pairwise bias favouring (fork, dish) turns an ambiguous
// mug-or-fork next to a dish into a fork, even when the dish is out of view
// (an untracked anchor joining the scene graph).
TEST(AnchoringSystem, JointRecognitionUsesContextOfAnchorsOutOfView) {
  AnchoringModel model = hand_built_model();
  const int e = model.crf.find_edge_type(kObjectEdgeType);
  const auto& et = model.crf.edge_type(e);
  const int f_count = et.num_effective_features();
  const int bias = f_count - 1;
  const int k = 3;
  std::vector<double> w(model.crf.parameters().begin(), model.crf.parameters().end());
  const auto idx = model.crf.edge_parameter_index(e);
  w[static_cast<std::size_t>(idx[static_cast<std::size_t>((kFork + k * kDish) * f_count + bias)])] = 2.0;
  w[static_cast<std::size_t>(idx[static_cast<std::size_t>((kDish + k * kFork) * f_count + bias)])] = 2.0;
  model.crf.set_parameters(w);

  AnchoringSystem sys(model, lose_at_once());
  sys.process(frame(1.0, {detection(1, {1.0, 0.3, 0.8}, {0.05, 0.05, 0.9})}));  // a dish
  sys.process(frame(2.0, {}));                                                  // the dish goes out of view
  const FrameResult r = sys.process(frame(3.0, {detection(2, {1.0, 0.0, 0.8}, {0.55, 0.45, 0.0})}));
  EXPECT_EQ(r.scene_graph_nodes, 2);
  EXPECT_EQ(r.scene_graph_edges, 1);
  ASSERT_EQ(r.category_of_detection.size(), 1u);
  EXPECT_EQ(r.category_of_detection[0], kFork);
  // Without the CRF the local top class wins.
  AnchoringOptions local = lose_at_once();
  local.joint_recognition = false;
  AnchoringSystem loc(model, local);
  loc.process(frame(1.0, {detection(1, {1.0, 0.3, 0.8}, {0.05, 0.05, 0.9})}));
  loc.process(frame(2.0, {}));
  EXPECT_EQ(loc.process(frame(3.0, {detection(2, {1.0, 0.0, 0.8}, {0.55, 0.45, 0.0})})).category_of_detection[0], kMug);
  // Out of context range: no edge, the local evidence decides.
  AnchoringSystem far(model, lose_at_once());
  far.process(frame(1.0, {detection(1, {1.0, 0.9, 0.8}, {0.05, 0.05, 0.9})}));
  far.process(frame(2.0, {}));
  const FrameResult rf = far.process(frame(3.0, {detection(2, {1.0, 0.0, 0.8}, {0.55, 0.45, 0.0})}));
  EXPECT_EQ(rf.scene_graph_nodes, 1);
  EXPECT_EQ(rf.category_of_detection[0], kMug);
}

TEST(AnchoringSystem, TrackCategoryRulesDifferOnSkewedEvidence) {
  // Four frames weakly for mug, one very strongly for fork: the vote says
  // mug, the fused probability says fork.
  const AnchoringModel model = hand_built_model();
  AnchoringOptions fused;
  fused.track_category = TrackCategoryRule::kFusedProbability;
  AnchoringSystem vote_sys(model), fused_sys(model, fused);
  std::vector<std::vector<double>> confs{
      {0.5, 0.45, 0.05}, {0.5, 0.45, 0.05}, {0.5, 0.45, 0.05}, {0.5, 0.45, 0.05}, {0.001, 0.998, 0.001}};
  for (std::size_t t = 0; t < confs.size(); ++t) {
    vote_sys.process(frame(static_cast<double>(t), {detection(1, {1.0, 0.0, 0.8}, confs[t])}));
    fused_sys.process(frame(static_cast<double>(t), {detection(1, {1.0, 0.0, 0.8}, confs[t])}));
  }
  EXPECT_EQ(vote_sys.world()[0].track_category, kMug);
  EXPECT_EQ(fused_sys.world()[0].track_category, kFork);
}

TEST(AnchoringSystem, ConditionalDistributionsMatchEnumeration) {
  pgm::FactorGraph g;
  g.add_variables(3, 2);
  g.add_unary(0, Eigen::Array2d(0.2, -0.1));
  Eigen::MatrixXd p(2, 2);
  p << 0.5, -0.3, 0.1, 0.7;
  g.add_pairwise(0, 1, p);
  g.add_pairwise(1, 2, -p);
  const pgm::Assignment a{1, 0, 1};
  const auto d = conditional_distributions(g, a);
  for (int v = 0; v < 3; ++v) {
    pgm::Assignment x = a;
    double z = 0.0;
    std::array<double, 2> s{};
    for (int l = 0; l < 2; ++l) {
      x[static_cast<std::size_t>(v)] = l;
      s[static_cast<std::size_t>(l)] = std::exp(g.log_score(x));
      z += s[static_cast<std::size_t>(l)];
    }
    for (int l = 0; l < 2; ++l)
      EXPECT_NEAR(d[static_cast<std::size_t>(v)][l], s[static_cast<std::size_t>(l)] / z, 1e-12);
  }
}

TEST(AnchoringSystem, EventsSerialiseWithTheirScores) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model);
  sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf)}));
  sys.process(frame(2.0, {}));
  const FrameResult r = sys.process(frame(3.0, {detection(2, {1.05, 0.0, 0.8}, kMugConf)}));
  const nlohmann::json j = to_json(*first(r, EventKind::kReacquire), kCategories);
  EXPECT_EQ(j["kind"], "reacquire");
  EXPECT_EQ(j["symbol"], "mug1");
  EXPECT_EQ(j["track_id"], 2);
  EXPECT_LT(j["similarity"].get<double>(), 0.0);
  EXPECT_EQ(j["candidates"], 1);
  const nlohmann::json w = to_json(sys.world());
  ASSERT_EQ(w["anchors"].size(), 1u);
  EXPECT_EQ(w["anchors"][0]["state"], "tracked");
  EXPECT_EQ(w["anchors"][0]["category"], "mug");
}

TEST(AnchoringSystem, RejectsDetectionsWithTheWrongNumberOfConfidences) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model);
  EXPECT_THROW(sys.process(frame(1.0, {detection(1, {1, 0, 0.8}, {0.5, 0.5})})), std::invalid_argument);
}

}  // namespace
}  // namespace anchoring

namespace anchoring {
namespace {

TEST(AnchoringLifeCycle, ATrackIdMissingForAFewFramesKeepsItsAnchor) {
  const AnchoringModel model = hand_built_model();
  AnchoringOptions o;
  o.lose_after_missed_frames = 3;
  AnchoringSystem sys(model, o);
  sys.process(frame(1.0, {detection(7, {1.0, 0.0, 0.8}, kMugConf)}));
  for (double t : {2.0, 3.0}) {
    const FrameResult r = sys.process(frame(t, {}));
    EXPECT_EQ(count(r, EventKind::kLose), 0) << t;
    EXPECT_TRUE(sys.world()[0].tracked());
  }
  // The id comes back: Track, not a new decision.
  FrameResult r = sys.process(frame(4.0, {detection(7, {1.01, 0.0, 0.8}, kMugConf)}));
  EXPECT_EQ(count(r, EventKind::kTrack), 1);
  EXPECT_EQ(count(r, EventKind::kReacquire) + count(r, EventKind::kDiscover), 0);
  EXPECT_EQ(sys.world()[0].missed_frames, 0);
  // Missing three frames in a row: lost on the third.
  EXPECT_EQ(count(sys.process(frame(5.0, {})), EventKind::kLose), 0);
  EXPECT_EQ(count(sys.process(frame(6.0, {})), EventKind::kLose), 0);
  EXPECT_EQ(count(sys.process(frame(7.0, {})), EventKind::kLose), 1);
  EXPECT_FALSE(sys.world()[0].tracked());
  EXPECT_EQ(sys.world()[0].last_track_id, 7);
}

TEST(AnchoringLifeCycle, AReturningTrackIdIsReacquiredWithoutTheSimilarity) {
  const AnchoringModel model = hand_built_model();
  AnchoringOptions o;
  o.lose_after_missed_frames = 1;
  o.association.threshold = -10.0;  // the similarity would never reacquire
  AnchoringSystem sys(model, o);
  sys.process(frame(1.0, {detection(7, {1.0, 0.0, 0.8}, kMugConf)}));
  sys.process(frame(2.0, {}));
  const FrameResult r = sys.process(frame(3.0, {detection(7, {1.2, 0.0, 0.8}, kMugConf)}));
  ASSERT_EQ(count(r, EventKind::kReacquire), 1);
  EXPECT_TRUE(first(r, EventKind::kReacquire)->returning);
  EXPECT_EQ(sys.world().size(), 1);
  EXPECT_TRUE(sys.world()[0].tracked());
  EXPECT_EQ(to_json(*first(r, EventKind::kReacquire), kCategories)["returning"], true);
  // Switched off: the similarity decides, and here creates a new anchor.
  o.reacquire_returning_track_ids = false;
  AnchoringSystem plain(model, o);
  plain.process(frame(1.0, {detection(7, {1.0, 0.0, 0.8}, kMugConf)}));
  plain.process(frame(2.0, {}));
  EXPECT_EQ(count(plain.process(frame(3.0, {detection(7, {1.2, 0.0, 0.8}, kMugConf)})), EventKind::kDiscover), 1);
}

TEST(AnchoringLifeCycle, ANewTrackIdMayClaimAnAnchorWhoseIdIsMissing) {
  const AnchoringModel model = hand_built_model();
  AnchoringSystem sys(model);  // lose_after_missed_frames > 1
  sys.process(frame(1.0, {detection(7, {1.0, 0.0, 0.8}, kMugConf)}));
  const FrameResult r = sys.process(frame(2.0, {detection(8, {1.02, 0.0, 0.8}, kMugConf)}));
  ASSERT_EQ(count(r, EventKind::kReacquire), 1);
  EXPECT_EQ(count(r, EventKind::kDiscover), 0);
  EXPECT_EQ(sys.world().size(), 1);
  EXPECT_EQ(sys.world()[0].track_id, 8);
}

// One detection of an object at `at` seen by a camera looking along x, then
// frames without detections at `stamps`.
void see_then_watch_empty(AnchoringSystem& sys, const Eigen::Vector3d& at, std::initializer_list<double> stamps) {
  Frame f = frame(1.0, {detection(1, at, kMugConf)});
  f.camera_pose = looking_along_x();
  sys.process(f);
  f.detections.clear();
  for (double t : stamps) {
    f.stamp = t;
    sys.process(f);
  }
}

TEST(NegativeEvidence, AnAnchorSeenEmptyWithoutACloudIsLostThenDestroyed) {
  const AnchoringModel model = hand_built_model();
  const CameraIntrinsics k = small_camera();
  AnchoringSystem sys(model, {}, k);  // lose after 2 unseen views, destroy after 4
  Frame f = frame(1.0, {detection(1, {1.5, 0.0, 0.0}, kMugConf)});
  f.camera_pose = looking_along_x();
  sys.process(f);
  f.detections.clear();
  std::vector<int> loses, destroys;
  for (int i = 0; i < 4; ++i) {
    f.stamp = 2.0 + i;
    const FrameResult r = sys.process(f);
    loses.push_back(count(r, EventKind::kLose));
    destroys.push_back(count(r, EventKind::kDestroy));
  }
  EXPECT_EQ(loses, (std::vector<int>{0, 1, 0, 0}));
  EXPECT_EQ(destroys, (std::vector<int>{0, 0, 0, 1}));
  EXPECT_EQ(sys.world().size(), 0);
}

TEST(NegativeEvidence, NoEvidenceOutOfViewBehindACloserDetectionOrWithACloud) {
  const AnchoringModel model = hand_built_model();
  const CameraIntrinsics k = small_camera();
  AnchoringOptions o;
  o.negative_evidence.destroy_after_views = 1;
  o.negative_evidence.lose_after_views = 1;
  // Out of view: behind the camera.
  {
    AnchoringSystem sys(model, o, k);
    see_then_watch_empty(sys, {-1.5, 0.0, 0.0}, {2.0, 3.0, 4.0});
    EXPECT_EQ(sys.world().size(), 1);
    EXPECT_EQ(sys.world()[0].unseen_views, 0);
  }
  // Hidden behind a large box detected closer to the camera.
  {
    AnchoringSystem sys(model, o, k);
    Frame f = frame(1.0, {detection(1, {1.5, 0.0, 0.0}, kMugConf)});
    f.camera_pose = looking_along_x();
    sys.process(f);
    Detection wall = detection(2, {0.8, 0.0, 0.0}, {0.1, 0.1, 0.8});
    wall.box.size = Eigen::Vector3d(0.05, 0.4, 0.4);
    f.detections = {wall};
    for (double t : {2.0, 3.0, 4.0}) {
      f.stamp = t;
      sys.process(f);
    }
    ASSERT_EQ(sys.world().size(), 2);
    EXPECT_EQ(sys.world()[0].unseen_views, 0);
  }
  // A frame with a cloud is Algorithm 2's, not negative evidence's.
  {
    AnchoringSystem sys(model, o, k);
    Frame f = frame(1.0, {detection(1, {1.5, 0.0, 0.0}, kMugConf)});
    f.camera_pose = looking_along_x();
    sys.process(f);
    f.detections.clear();
    features::OrganizedCloud wall(k.width, k.height);
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u)
        wall.at(u, v) = Eigen::Vector3f((u - k.cx) / k.fx * 1.5, (v - k.cy) / k.fy * 1.5, 1.5);
    f.stamp = 2.0;
    sys.process(f, &wall);
    EXPECT_EQ(sys.world().size(), 1);
    EXPECT_EQ(sys.world()[0].unseen_views, 0);
  }
}

TEST(NegativeEvidence, AWidenedBoxMustBeWhollyInView) {
  // The camera sees 0.9 m either side at 1.5 m ahead; a 0.1 m box 0.75 m to
  // the side lies in view, the same box widened by 0.2 m on each side does
  // not: the object might be just outside the image.
  const AnchoringModel model = hand_built_model();
  const CameraIntrinsics k = small_camera();
  for (const double tolerance : {0.0, 0.2}) {
    AnchoringOptions o;
    o.negative_evidence.lose_after_views = 1;
    o.negative_evidence.destroy_after_views = 3;
    o.view_tolerance = tolerance;
    AnchoringSystem sys(model, o, k);
    see_then_watch_empty(sys, {1.5, -0.75, 0.0}, {2.0, 3.0, 4.0});
    if (tolerance == 0.0) {
      EXPECT_EQ(sys.world().size(), 0) << "in view and empty three times: destroyed";
    } else {
      ASSERT_EQ(sys.world().size(), 1);
      EXPECT_EQ(sys.world()[0].unseen_views, 0);
      EXPECT_TRUE(sys.world()[0].tracked()) << "never seen empty, so lost only after lose_after_missed_frames";
    }
  }
}

TEST(RemovedObjects, AnObjectJustBesideItsBoxIsFoundInTheWidenedBox) {
  // The object lies 0.1 m beside the box its anchor remembers (the error of
  // localisation between two stops): its points fill y in [-0.18, -0.08]
  // at the box's depth. Algorithm 2 on the box itself sees it empty; on the
  // box widened by 0.15 m it finds the points.
  const AnchoringModel model = hand_built_model();
  const CameraIntrinsics k = small_camera();
  features::OrganizedCloud beside(k.width, k.height);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double depth = 1.5;
      const double x = (u - k.cx) / k.fx * depth;  // camera x = -map y
      const double y = (v - k.cy) / k.fy * depth;  // camera y = -map z
      if (-x >= -0.18 && -x <= -0.08 && std::abs(y) <= 0.04) {
        beside.at(u, v) = Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(depth));
      }
    }
  }
  for (const double tolerance : {0.0, 0.15}) {
    AnchoringOptions o = lose_at_once();
    o.removed_object.min_points = 3;
    o.view_tolerance = tolerance;
    AnchoringSystem sys(model, o, k);
    Frame f = frame(1.0, {detection(1, {1.5, 0.0, 0.0}, kMugConf)});
    f.camera_pose = looking_along_x();
    sys.process(f);
    f.detections.clear();
    int destroyed = 0;
    for (double t : {2.0, 3.0, 4.0}) {
      f.stamp = t;
      destroyed += count(sys.process(f, &beside), EventKind::kDestroy);
    }
    EXPECT_EQ(destroyed, tolerance == 0.0 ? 1 : 0) << "tolerance " << tolerance;
  }
}

TEST(Merging, ADuplicateOfAnObjectIsMergedIntoTheOlderAnchor) {
  const AnchoringModel model = hand_built_model();
  AnchoringOptions o;
  o.merge.max_distance = 0.05;
  o.merge.min_overlap = 0.5;  // the two 0.1 m boxes 2 cm apart overlap by 0.67
  o.lose_after_missed_frames = 1;
  o.reacquire_returning_track_ids = false;
  o.association.threshold = -10.0;  // association never reacquires: a duplicate is made
  AnchoringSystem sys(model, o);
  sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf)}));
  sys.process(frame(2.0, {}));
  const std::string older = sys.world()[0].symbol;
  const AnchorId older_id = sys.world()[0].id;
  const FrameResult r = sys.process(frame(3.0, {detection(2, {1.02, 0.0, 0.8}, kMugConf)}));
  ASSERT_EQ(count(r, EventKind::kDiscover), 1);
  ASSERT_EQ(count(r, EventKind::kMerge), 1);
  const Event& m = *first(r, EventKind::kMerge);
  EXPECT_EQ(m.merged_into, older_id);
  EXPECT_NE(m.symbol, older);
  ASSERT_EQ(sys.world().size(), 1);
  EXPECT_EQ(sys.world()[0].symbol, older);
  EXPECT_TRUE(sys.world()[0].tracked());
  EXPECT_EQ(sys.world()[0].track_id, 2);
  EXPECT_NEAR(sys.world()[0].position.x(), 1.02, 1e-12);
  ASSERT_EQ(r.anchor_of_detection.size(), 1u);
  EXPECT_EQ(r.anchor_of_detection[0], older_id);
  EXPECT_EQ(to_json(m, kCategories)["merged_into"], older_id);
}

TEST(Merging, AnchorsSeenTogetherFarApartOrDissimilarAreNotMerged) {
  const AnchoringModel model = hand_built_model();
  AnchoringOptions o;
  o.merge.max_distance = 0.05;
  o.merge.min_overlap = 0.0;
  o.association.threshold = -10.0;
  // Seen together in one frame: two objects, never one.
  {
    AnchoringSystem sys(model, o);
    sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf), detection(2, {1.03, 0.0, 0.8}, kMugConf)}));
    for (double t : {2.0, 3.0, 4.0}) {
      const FrameResult r = sys.process(frame(t, {detection(2, {1.03, 0.0, 0.8}, kMugConf)}));
      EXPECT_EQ(count(r, EventKind::kMerge), 0);
    }
    EXPECT_EQ(sys.world().size(), 2);
  }
  // Farther apart than max_distance.
  {
    AnchoringOptions far = o;
    far.lose_after_missed_frames = 1;
    AnchoringSystem sys(model, far);
    sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf)}));
    sys.process(frame(2.0, {}));
    EXPECT_EQ(count(sys.process(frame(3.0, {detection(2, {1.1, 0.0, 0.8}, kMugConf)})), EventKind::kMerge), 0);
    EXPECT_EQ(sys.world().size(), 2);
  }
  // The similarity says "different" (another class).
  {
    AnchoringOptions diff = o;
    diff.lose_after_missed_frames = 1;
    AnchoringSystem sys(model, diff);
    sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf)}));
    sys.process(frame(2.0, {}));
    EXPECT_EQ(count(sys.process(frame(3.0, {detection(2, {1.0, 0.0, 0.8}, {0.0, 0.1, 0.9})})), EventKind::kMerge), 0);
    EXPECT_EQ(sys.world().size(), 2);
  }
  // Two knives side by side, 3 cm apart: close enough and "same" by the
  // similarity, but their boxes do not overlap. Merged when the overlap is
  // not asked for, kept apart when it is.
  for (const double min_overlap : {0.0, 0.3}) {
    AnchoringOptions side = o;
    side.lose_after_missed_frames = 1;
    side.merge.min_overlap = min_overlap;
    AnchoringSystem sys(model, side);
    Detection a = detection(1, {1.0, 0.0, 0.8}, kMugConf);
    a.box.size = Eigen::Vector3d(0.2, 0.02, 0.015);
    Detection b = a;
    b.track_id = 2;
    b.box.center.y() = 0.03;
    sys.process(frame(1.0, {a}));
    sys.process(frame(2.0, {}));
    EXPECT_EQ(count(sys.process(frame(3.0, {b})), EventKind::kMerge), min_overlap == 0.0 ? 1 : 0);
  }
  // Switched off.
  {
    AnchoringOptions off = o;
    off.lose_after_missed_frames = 1;
    off.merge.enabled = false;
    AnchoringSystem sys(model, off);
    sys.process(frame(1.0, {detection(1, {1.0, 0.0, 0.8}, kMugConf)}));
    sys.process(frame(2.0, {}));
    EXPECT_EQ(count(sys.process(frame(3.0, {detection(2, {1.0, 0.0, 0.8}, kMugConf)})), EventKind::kMerge), 0);
  }
}

TEST(AnchoringOptions, RejectsBadLifeCycleNegativeEvidenceAndMergeOptions) {
  AnchoringOptions o;
  o.lose_after_missed_frames = 0;
  EXPECT_THROW(o.validate(), pgm::OptionsError);
  o = {};
  o.negative_evidence.destroy_after_views = 0;
  EXPECT_THROW(o.validate(), pgm::OptionsError);
  o = {};
  o.negative_evidence.hidden_fraction = 1.5;
  EXPECT_THROW(o.validate(), pgm::OptionsError);
  o = {};
  o.merge.max_distance = -1.0;
  EXPECT_THROW(o.validate(), pgm::OptionsError);
  o = {};
  o.merge.min_overlap = 1.5;
  EXPECT_THROW(o.validate(), pgm::OptionsError);
  o = {};
  o.view_tolerance = -0.1;
  EXPECT_THROW(o.validate(), pgm::OptionsError);
  EXPECT_NO_THROW(AnchoringOptions{}.validate());
}

}  // namespace
}  // namespace anchoring
