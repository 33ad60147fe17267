#pragma once
// The experiments of Section 5: leave-one-scene-out cross-validation over a
// folder of recordings with ground truth (Section 5.2). For every scene the
// CRF and the similarity SVM are trained on the other scenes, the pipeline
// runs on the left-out scene and is scored:
// - Table 4: the similarity SVM of each feature set (a)-(d) on the
//   transformed dataset (pairs from a ground-truth-association run, one per
//   new track id x untracked anchor in the gating region);
// - Tables 5/6: the association decisions in normal operation (one per new
//   track id whose best assignment proposed an untracked anchor);
// - Table 7: per-track category accuracy by majority vote (Section 5.4) of
//   Loc (local top class), CRF+A (scene graph with the anchors out of view,
//   a second CRF of the fold trained and run without confidences), CRF+Loc (local confidences, tracked anchors of the
//   current frame only) and CRF+A+Loc (the full system), for the small
//   objects (fork, knife, spoon), the others and in total;
// - the CRF+A+Loc confusion matrix per track (Fig. 12), the similarity
//   samples of set (a) with an SVM boundary (Fig. 11);
// - removed-object detection against the recordings' `truth` lines;
// - timings.
// CRF+A and CRF+Loc are computed on the state of the full system's world
// model after each frame (same anchors, same boxes), with the same CRF.

#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anchoring/anchoring_system.hpp"
#include "anchoring/similarity.hpp"
#include "anchoring/training.hpp"

namespace anchoring {

struct EvaluationOptions {
  /// Training of each fold; data.feature_set is the SVM used by the system
  /// (Tables 5-7); Table 4 trains one SVM per feature set (a)-(d).
  AnchoringTrainingOptions training;
  /// The pipeline on the left-out scene.
  AnchoringOptions system;
  /// Only the first `max_scenes` scenes (in name order) are used; 0 = all.
  int max_scenes = 0;
  /// When not empty, the event log of each left-out scene is written to
  /// events_dir/<scene>.jsonl (the `anchoring run` format).
  std::filesystem::path events_dir;
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

/// Classification report of one class (Tables 4 and 6).
struct ClassReport {
  double precision = 0.0, recall = 0.0, f1 = 0.0;
  int support = 0;
};
/// Report of a two-class decision: "different object", "same object" and the
/// support-weighted average ("avg / total").
struct BinaryReport {
  ClassReport different, same, average;
  double accuracy = 0.0;
};
/// From counts: truth same/different x predicted same/different.
BinaryReport make_binary_report(int same_as_same, int same_as_different, int different_as_same,
                                int different_as_different);

/// Table 5: rows = truth of the proposed anchor, columns = decision.
struct AssociationDecisions {
  int different_created = 0, different_associated = 0;
  int same_created = 0, same_associated = 0;
  int total() const { return different_created + different_associated + same_created + same_associated; }
};

struct AccuracyCell {
  int correct = 0, total = 0;
  double accuracy() const { return total == 0 ? 0.0 : static_cast<double>(correct) / total; }
};
/// One Table 7 column: small objects, others, total.
struct MethodAccuracy {
  AccuracyCell small, others, total;
};

struct RemovalScore {
  int destroyed = 0;           // Destroy events
  int destroyed_removed = 0;   // ... of an anchor whose object had been removed
  int destroyed_artifact = 0;  // ... of an anchor of an artifact (no physical object: truth object null)
  /// Destroy events of present objects after which the object was anchored
  /// again (a new anchor, or the Reacquire of another, took its detections).
  int destroyed_present_reanchored = 0;
  int removed = 0;           // removed objects that had an anchor when removed
  int removed_detected = 0;  // ... whose anchor was destroyed afterwards
  /// Destroy events of objects still on the table.
  int destroyed_present() const { return destroyed - destroyed_removed - destroyed_artifact; }
  /// Share of the Destroy events that were right: the object was removed, or
  /// there never was one.
  double precision() const {
    return destroyed == 0 ? 0.0 : static_cast<double>(destroyed_removed + destroyed_artifact) / destroyed;
  }
  double recall() const { return removed == 0 ? 0.0 : static_cast<double>(removed_detected) / removed; }
};

/// How well the world model keeps one anchor per object. Every anchor that
/// ever existed is counted with the truth object most of its detections came
/// from (an anchor merged into another hands its detections over).
struct WorldModelScore {
  int objects = 0;           // real objects that are the majority object of some anchor
  int object_anchors = 0;    // anchors whose detections are mostly a real object
  int duplicates = 0;        // object_anchors - objects
  int artifact_anchors = 0;  // anchors whose detections are mostly artifacts
  int merges = 0;            // Merge events
  int merges_right = 0;      // ... of two anchors of the same object
  int merges_wrong = 0;      // ... of anchors of different objects (or an artifact)
  double anchors_per_object() const { return objects == 0 ? 0.0 : static_cast<double>(object_anchors) / objects; }
};

struct EvaluationTimings {
  std::vector<double> training_seconds;     // per fold
  double feature_extraction_seconds = 0.0;  // per scene graph (mean)
  double inference_seconds = 0.0;           // per scene graph (mean, MAP only)
  double frame_pipeline_seconds = 0.0;      // per frame (mean, AnchoringSystem::process)
  long scene_graphs = 0;                    // graphs timed
  long frames = 0;
  double total_seconds = 0.0;
};

/// Per scene (fold) summary.
struct FoldResult {
  std::string scene;
  long frames = 0;
  int tracks = 0;
  AccuracyCell full_system;  // CRF+A+Loc, total
  AccuracyCell local;        // Loc, total
  /// The L2 strengths the fold's CRF (with confidences) was trained with,
  /// chosen inside the fold's training scenes unless fixed by the options
  /// (l2_edge pgm::kNoEdges: no context).
  double crf_l2_node = 0.0;
  double crf_l2_edge = 0.0;
  std::string crf_variant;  // the chosen sharing when the selection chose it
};

/// Names of the Table 7 methods, in column order.
inline const std::array<std::string, 4> kTable7Methods = {"Loc", "CRF+A", "CRF+Loc", "CRF+A+Loc"};

struct EvaluationResults {
  std::vector<std::string> categories;
  std::vector<std::string> scenes;
  /// Table 4, keys "a".."d".
  std::map<std::string, BinaryReport> similarity;
  std::map<std::string, std::array<int, 4>> similarity_counts;  // same->same, same->diff, diff->same, diff->diff
  /// Table 5 / 6 as the paper counts them: one decision per new track id
  /// (its first Reacquire / Discover) that had an untracked anchor to choose.
  AssociationDecisions decisions;
  BinaryReport association;
  /// The same for track ids seen before (a Reacquire / Discover of a track
  /// that had been lost), reported apart: most are trivially right.
  AssociationDecisions returning_decisions;
  BinaryReport returning_association;
  WorldModelScore world_model;
  /// Table 7, keys kTable7Methods.
  std::map<std::string, MethodAccuracy> accuracy;
  /// Fig. 12: rows truth, columns the CRF+A+Loc track category (per track).
  std::vector<std::vector<int>> confusion;
  /// Fig. 11: the set (a) pairs of every scene (raw distance, type
  /// difference, same) and the set (a) SVM trained on all of them.
  std::vector<std::array<double, 3>> similarity_samples;
  SimilarityModel similarity_all;
  RemovalScore removal;
  EvaluationTimings timings;
  std::vector<FoldResult> folds;
};

/// Progress: a short message, the fold (1-based) and the number of folds.
using EvaluationProgress = std::function<void(const std::string& message, int fold, int folds)>;

/// Recordings of a dataset: the sub-directories of `dataset` holding a
/// recording (recording.jsonl), sorted by name. Throws std::runtime_error
/// when there are fewer than two.
std::vector<std::filesystem::path> list_recordings(const std::filesystem::path& dataset);

/// Runs the whole experiment. Throws RecordingError for malformed
/// recordings, std::invalid_argument when a fold cannot be trained.
EvaluationResults run_evaluation(const std::filesystem::path& dataset, const EvaluationOptions& options,
                                 const EvaluationProgress& progress = {});

/// Every figure by stable keys (docs/anchoring/evaluation.md lists them).
nlohmann::json to_json(const EvaluationResults& r);

}  // namespace anchoring
