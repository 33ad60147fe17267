// The evaluation of Section 5 end to end: `anchoring simulate` writes a small
// dataset (three short scenes), `anchoring evaluate` runs leave-one-scene-out
// on it; results.json must hold every figure, report.md and the images must
// exist, and the Table 7 accuracies of Loc and CRF+A+Loc must agree with a
// recount from the recordings and the event logs the evaluation wrote.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "anchoring/evaluation.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/track_evaluation.hpp"

namespace {

namespace fs = std::filesystem;

struct Recount {
  int tracks = 0, crf_correct = 0, loc_correct = 0, small_tracks = 0, crf_small_correct = 0;
};

int argmax_votes(const std::vector<int>& v) {
  int best = 0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] > v[static_cast<std::size_t>(best)]) best = static_cast<int>(i);
  return best;
}

// Per-track majority votes recounted from the recording (truth, local top
// class) and the event log (the anchor each detection went to and the
// category its Relabel events gave it up to that frame).
void recount_scene(const fs::path& recording, const fs::path& events, Recount& out) {
  std::map<std::int64_t, std::vector<nlohmann::json>> events_of_frame;
  std::ifstream in(events);
  ASSERT_TRUE(in) << events;
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("frame")) events_of_frame[j["frame"].get<std::int64_t>()].push_back(j);
  }
  anchoring::RecordingReader reader(recording, {.check_clouds = false});
  const auto& cats = reader.header().categories;
  auto index_of = [&](const std::string& name) {
    return static_cast<int>(std::find(cats.begin(), cats.end(), name) - cats.begin());
  };
  std::map<std::int64_t, int> category_of_anchor;
  struct Votes {
    int truth = -1;
    std::vector<int> crf, loc;
  };
  std::map<std::int64_t, Votes> tracks;
  std::int64_t frame_index = 0;
  while (auto item = reader.next()) {
    const auto* frame = std::get_if<anchoring::Frame>(&*item);
    if (frame == nullptr) continue;
    std::map<int, std::int64_t> anchor_of_detection;
    for (const auto& e : events_of_frame[frame_index]) {
      const std::string kind = e["kind"];
      if (kind == "relabel") category_of_anchor[e["anchor"].get<std::int64_t>()] = index_of(e["to"]);
      if ((kind == "track" || kind == "reacquire" || kind == "discover") && e.contains("detection")) {
        anchor_of_detection[e["detection"].get<int>()] = e["anchor"].get<std::int64_t>();
      }
    }
    for (std::size_t d = 0; d < frame->detections.size(); ++d) {
      const auto& det = frame->detections[d];
      if (!det.track_id || !det.truth || !det.truth->category) continue;
      Votes& v = tracks[*det.track_id];
      if (v.truth < 0) {
        v.truth = index_of(*det.truth->category);
        v.crf.assign(cats.size(), 0);
        v.loc.assign(cats.size(), 0);
      }
      ++v.loc[static_cast<std::size_t>(std::max_element(det.confidences.begin(), det.confidences.end()) -
                                       det.confidences.begin())];
      const auto a = anchor_of_detection.find(static_cast<int>(d));
      if (a != anchor_of_detection.end()) {
        const auto c = category_of_anchor.find(a->second);
        if (c != category_of_anchor.end()) ++v.crf[static_cast<std::size_t>(c->second)];
      }
    }
    ++frame_index;
  }
  for (const auto& [id, v] : tracks) {
    const bool voted = std::any_of(v.crf.begin(), v.crf.end(), [](int x) { return x > 0; });
    const bool ok = voted && argmax_votes(v.crf) == v.truth;
    ++out.tracks;
    out.crf_correct += ok ? 1 : 0;
    out.loc_correct += argmax_votes(v.loc) == v.truth ? 1 : 0;
    if (anchoring::is_small_category(cats[static_cast<std::size_t>(v.truth)])) {
      ++out.small_tracks;
      out.crf_small_correct += ok ? 1 : 0;
    }
  }
}

int run(const std::string& command) { return std::system(command.c_str()); }

TEST(Evaluation, WritesEveryFigureAndItsAccuraciesAgreeWithARecountFromTheEventLogs) {
  const fs::path dir = fs::temp_directory_path() / ("anchoring_evaluation_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string app = ANCHORING_APP;
  ASSERT_EQ(run(app + " simulate --out " + (dir / "sim").string() +
                " --scenes 3 --seed 11 --min-stops 2 --max-stops 2 --dwell-time 8 --width 48 --height 36"
                " --cloud-every 4 > " +
                (dir / "simulate.log").string() + " 2>&1"),
            0);
  ASSERT_EQ(run(app + " evaluate " + (dir / "sim").string() + " --out " + (dir / "eval").string() +
                " --max-evaluations 40 --frame-stride 4 --threads 1 --l2-node auto --l2-edge auto > " +
                (dir / "evaluate.log").string() + " 2>&1"),
            0)
      << "see " << (dir / "evaluate.log");

  std::ifstream in(dir / "eval" / "results.json");
  ASSERT_TRUE(in);
  const nlohmann::json r = nlohmann::json::parse(in);
  for (const char* key :
       {"categories", "scenes", "table4_similarity", "table5_decisions", "table6_association", "table7_accuracy",
        "fig12_confusion", "fig11_similarity", "removed_objects", "timings", "folds", "options", "command"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
  for (const char* set : {"a", "b", "c", "d"}) {
    ASSERT_TRUE(r["table4_similarity"].contains(set)) << set;
    for (const char* cls : {"different", "same", "average"}) {
      for (const char* f : {"precision", "recall", "f1", "support"}) {
        EXPECT_TRUE(r["table4_similarity"][set][cls].contains(f)) << set << ' ' << cls << ' ' << f;
      }
    }
  }
  // Each fold records the CRF strengths chosen inside its training scenes
  // (two training scenes: leave-one-group-out with two inner folds).
  ASSERT_EQ(r["folds"].size(), 3u);
  for (const auto& f : r["folds"]) {
    ASSERT_TRUE(f.contains("crf_l2_node") && f.contains("crf_l2_edge")) << f.dump();
    EXPECT_TRUE(f["crf_l2_node"].is_number()) << f.dump();
    EXPECT_TRUE(f["crf_l2_edge"].is_number() || f["crf_l2_edge"] == "no edges") << f.dump();
  }
  for (const auto& m : anchoring::kTable7Methods) {
    ASSERT_TRUE(r["table7_accuracy"].contains(m)) << m;
    for (const char* part : {"small", "others", "total"}) EXPECT_TRUE(r["table7_accuracy"][m].contains(part));
  }
  for (const char* key : {"training_seconds_per_fold", "feature_extraction_seconds_per_scene_graph",
                          "inference_seconds_per_scene_graph", "frame_pipeline_seconds_per_frame"}) {
    EXPECT_TRUE(r["timings"].contains(key)) << key;
  }
  for (const char* key : {"precision", "recall", "destroyed", "destroyed_removed", "destroyed_artifact",
                          "destroyed_present", "destroyed_present_reanchored", "removed", "removed_detected"}) {
    EXPECT_TRUE(r["removed_objects"].contains(key)) << key;
  }
  // Every Destroy is of exactly one kind.
  const auto& ro = r["removed_objects"];
  EXPECT_EQ(ro["destroyed"].get<int>(), ro["destroyed_removed"].get<int>() + ro["destroyed_artifact"].get<int>() +
                                            ro["destroyed_present"].get<int>());
  EXPECT_LE(ro["destroyed_present_reanchored"].get<int>(), ro["destroyed_present"].get<int>());
  EXPECT_EQ(r["scenes"].size(), 3u);
  EXPECT_EQ(r["timings"]["training_seconds_per_fold"].size(), 3u);
  for (const char* f : {"report.md", "confusion.png", "similarity.png"}) {
    EXPECT_TRUE(fs::exists(dir / "eval" / f)) << f;
    EXPECT_GT(fs::file_size(dir / "eval" / f), 100u) << f;
  }
  std::ifstream report(dir / "eval" / "report.md");
  const std::string md((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  for (const char* s : {"Table 4", "Table 5", "Table 6", "Table 7", "confusion.png", "similarity.png",
                        "anchoring evaluate", "Timings", "Removed-object"}) {
    EXPECT_NE(md.find(s), std::string::npos) << s;
  }

  // Recount Table 7 (Loc and CRF+A+Loc) from the recordings and event logs.
  Recount rc;
  for (const auto& scene : r["scenes"]) {
    const std::string name = scene;
    recount_scene(dir / "sim" / name, dir / "eval" / "events" / (name + ".jsonl"), rc);
  }
  const auto& t7 = r["table7_accuracy"];
  ASSERT_GT(rc.tracks, 0);
  EXPECT_EQ(t7["CRF+A+Loc"]["total"]["total"].get<int>(), rc.tracks);
  EXPECT_EQ(t7["CRF+A+Loc"]["total"]["correct"].get<int>(), rc.crf_correct);
  EXPECT_EQ(t7["CRF+A+Loc"]["small"]["total"].get<int>(), rc.small_tracks);
  EXPECT_EQ(t7["CRF+A+Loc"]["small"]["correct"].get<int>(), rc.crf_small_correct);
  EXPECT_EQ(t7["Loc"]["total"]["correct"].get<int>(), rc.loc_correct);
  // The confusion matrix holds every voted track once, its diagonal the correct ones.
  int diagonal = 0, sum = 0;
  const auto& m = r["fig12_confusion"]["matrix"];
  for (std::size_t i = 0; i < m.size(); ++i) {
    for (std::size_t j = 0; j < m[i].size(); ++j) {
      sum += m[i][j].get<int>();
      if (i == j) diagonal += m[i][j].get<int>();
    }
  }
  EXPECT_EQ(diagonal, rc.crf_correct);
  EXPECT_LE(sum, rc.tracks);
  fs::remove_all(dir);
}

TEST(Evaluation, BinaryReportMatchesHandCountedPrecisionAndRecall) {
  // Table 5 of the paper: 228 same associated, 11 same created new, 5
  // different associated, 28 different created new -> Table 6.
  const auto r = anchoring::make_binary_report(228, 11, 5, 28);
  EXPECT_NEAR(r.same.precision, 228.0 / 233.0, 1e-12);
  EXPECT_NEAR(r.same.recall, 228.0 / 239.0, 1e-12);
  EXPECT_NEAR(r.different.precision, 28.0 / 39.0, 1e-12);
  EXPECT_NEAR(r.different.recall, 28.0 / 33.0, 1e-12);
  EXPECT_EQ(r.same.support, 239);
  EXPECT_EQ(r.different.support, 33);
  EXPECT_NEAR(r.accuracy, 256.0 / 272.0, 1e-12);  // the paper's 94.12 %
  EXPECT_NEAR(r.same.f1, 0.97, 0.005);
  EXPECT_NEAR(r.different.f1, 0.78, 0.005);
}

}  // namespace
