#pragma once
// Per-track evaluation of category decisions (Section 5.4, Table 7): the
// category of a track is the class reported most often for its track id —
// by the CRF (the system) or by the local recogniser's top class (the Loc
// baseline) — or, alternatively, the class of largest fused probability
// (sum over the track's frames of log P). Scored against the detections'
// ground truth; artifacts and detections without truth or track id are left
// out. Also scores the association: how many anchors a true object got.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anchoring/anchoring_system.hpp"
#include "anchoring/recording.hpp"

namespace anchoring {

struct CategoryScore {
  int correct = 0;
  int total = 0;
  double accuracy() const { return total == 0 ? 0.0 : static_cast<double>(correct) / total; }
};

struct TrackEvaluationReport {
  CategoryScore crf_vote;        // majority vote of the system's per-frame category
  CategoryScore crf_fused;       // argmax of the fused per-frame distributions
  CategoryScore local_vote;      // majority vote of the local top class (Loc)
  CategoryScore crf_vote_small;  // the same restricted to fork, knife, spoon
  CategoryScore local_vote_small;
  int tracks = 0;
  int true_objects = 0;  // distinct truth objects seen
  int anchors_per_object_max = 0;
  double anchors_per_object_mean = 0.0;  // distinct anchors an object's detections went to
  int objects_sharing_an_anchor = 0;     // anchors that received detections of > 1 true object
};

class TrackEvaluator {
 public:
  explicit TrackEvaluator(std::vector<std::string> categories);
  /// Adds one processed frame (its detections with truth and the system's result).
  void add(const Frame& frame, const FrameResult& result);
  TrackEvaluationReport report() const;

 private:
  struct Track {
    int truth = -1;
    Eigen::VectorXi crf_votes, local_votes;
    Eigen::VectorXd fused;
  };
  std::vector<std::string> categories_;
  std::map<std::int64_t, Track> tracks_;
  std::map<std::string, std::vector<AnchorId>> anchors_of_object_;
  std::map<AnchorId, std::vector<std::string>> objects_of_anchor_;
};

/// True for the paper's "small objects" (fork, knife, spoon).
bool is_small_category(const std::string& name);

}  // namespace anchoring
