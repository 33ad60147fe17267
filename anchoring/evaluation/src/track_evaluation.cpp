#include "anchoring/track_evaluation.hpp"

#include <algorithm>
#include <cmath>

namespace anchoring {
namespace {

int argmax_first(const Eigen::VectorXi& v) {
  int best = 0;
  for (int l = 1; l < v.size(); ++l)
    if (v[l] > v[best]) best = l;
  return best;
}

void push_unique(std::vector<AnchorId>& v, AnchorId id) {
  if (std::find(v.begin(), v.end(), id) == v.end()) v.push_back(id);
}

}  // namespace

bool is_small_category(const std::string& name) { return name == "fork" || name == "knife" || name == "spoon"; }

TrackEvaluator::TrackEvaluator(std::vector<std::string> categories) : categories_(std::move(categories)) {}

void TrackEvaluator::add(const Frame& frame, const FrameResult& result) {
  const int k = static_cast<int>(categories_.size());
  for (std::size_t i = 0; i < frame.detections.size(); ++i) {
    const Detection& d = frame.detections[i];
    if (!d.truth || d.truth->is_artifact() || !d.truth->category) continue;
    const int truth =
        static_cast<int>(std::find(categories_.begin(), categories_.end(), *d.truth->category) - categories_.begin());
    if (truth >= k) continue;
    if (i < result.anchor_of_detection.size() && result.anchor_of_detection[i] >= 0) {
      const AnchorId a = result.anchor_of_detection[i];
      push_unique(anchors_of_object_[*d.truth->object], a);
      auto& objs = objects_of_anchor_[a];
      if (std::find(objs.begin(), objs.end(), *d.truth->object) == objs.end()) objs.push_back(*d.truth->object);
    }
    if (!d.track_id) continue;
    Track& t = tracks_[*d.track_id];
    if (t.crf_votes.size() == 0) {
      t.crf_votes = Eigen::VectorXi::Zero(k);
      t.local_votes = Eigen::VectorXi::Zero(k);
      t.fused = Eigen::VectorXd::Zero(k);
    }
    t.truth = truth;
    const auto local =
        static_cast<int>(std::max_element(d.confidences.begin(), d.confidences.end()) - d.confidences.begin());
    ++t.local_votes[local];
    if (i < result.category_of_detection.size() && result.category_of_detection[i] >= 0) {
      ++t.crf_votes[result.category_of_detection[i]];
    }
    if (i < result.distribution_of_detection.size() && result.distribution_of_detection[i].size() == k) {
      for (int l = 0; l < k; ++l) t.fused[l] += std::log(std::max(result.distribution_of_detection[i][l], 1e-300));
    }
  }
}

TrackEvaluationReport TrackEvaluator::report() const {
  TrackEvaluationReport r;
  for (const auto& [id, t] : tracks_) {
    if (t.truth < 0) continue;
    ++r.tracks;
    const bool small = is_small_category(categories_[static_cast<std::size_t>(t.truth)]);
    const bool crf_ok = t.crf_votes.sum() > 0 && argmax_first(t.crf_votes) == t.truth;
    Eigen::Index fused_best = 0;
    t.fused.maxCoeff(&fused_best);
    const bool fused_ok = t.crf_votes.sum() > 0 && static_cast<int>(fused_best) == t.truth;
    const bool local_ok = argmax_first(t.local_votes) == t.truth;
    ++r.crf_vote.total;
    ++r.crf_fused.total;
    ++r.local_vote.total;
    r.crf_vote.correct += crf_ok;
    r.crf_fused.correct += fused_ok;
    r.local_vote.correct += local_ok;
    if (small) {
      ++r.crf_vote_small.total;
      ++r.local_vote_small.total;
      r.crf_vote_small.correct += crf_ok;
      r.local_vote_small.correct += local_ok;
    }
  }
  r.true_objects = static_cast<int>(anchors_of_object_.size());
  long sum = 0;
  for (const auto& [obj, anchors] : anchors_of_object_) {
    sum += static_cast<long>(anchors.size());
    r.anchors_per_object_max = std::max(r.anchors_per_object_max, static_cast<int>(anchors.size()));
  }
  r.anchors_per_object_mean = r.true_objects == 0 ? 0.0 : static_cast<double>(sum) / r.true_objects;
  for (const auto& [a, objs] : objects_of_anchor_) r.objects_sharing_an_anchor += objs.size() > 1 ? 1 : 0;
  return r;
}

}  // namespace anchoring
