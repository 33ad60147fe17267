#include "anchoring/recording_statistics.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace anchoring {

bool is_small_object_category(const std::string& c) { return c == "fork" || c == "knife" || c == "spoon"; }

namespace {
double ratio(std::int64_t a, std::int64_t b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0; }

int argmax(const std::vector<double>& v) { return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin()); }
}  // namespace

double RecordingSummary::small_track_accuracy() const { return ratio(small_tracks_correct, small_tracks); }
double RecordingSummary::other_track_accuracy() const { return ratio(other_tracks_correct, other_tracks); }
double RecordingSummary::total_track_accuracy() const {
  return ratio(small_tracks_correct + other_tracks_correct, small_tracks + other_tracks);
}
double RecordingSummary::artifact_track_rate() const { return ratio(artifact_tracks, tracks); }

void RecordingSummary::merge(const RecordingSummary& o) {
  recordings += o.recordings;
  frames += o.frames;
  clouds += o.clouds;
  detections += o.detections;
  artifact_detections += o.artifact_detections;
  observation_seconds += o.observation_seconds;
  tracks += o.tracks;
  artifact_tracks += o.artifact_tracks;
  unlabelled_tracks += o.unlabelled_tracks;
  objects += o.objects;
  for (const auto& [k, v] : o.objects_per_category) objects_per_category[k] += v;
  for (const auto& [k, v] : o.tracks_per_category) tracks_per_category[k] += v;
  small_tracks += o.small_tracks;
  small_tracks_correct += o.small_tracks_correct;
  other_tracks += o.other_tracks;
  other_tracks_correct += o.other_tracks_correct;
  small_detections += o.small_detections;
  small_detections_correct += o.small_detections_correct;
  other_detections += o.other_detections;
  other_detections_correct += o.other_detections_correct;
  fluents += o.fluents;
  removed += o.removed;
  max_track_spread = std::max(max_track_spread, o.max_track_spread);
}

void RecordingStatistics::begin(const RecordingHeader& header) {
  header_ = header;
  tracks_.clear();
  objects_.clear();
  first_stamp_.reset();
  last_stamp_.reset();
  ++summary_.recordings;
}

void RecordingStatistics::add(const RecordingItem& item) {
  if (std::holds_alternative<FluentLine>(item)) {
    ++summary_.fluents;
    return;
  }
  if (const auto* t = std::get_if<TruthLine>(&item)) {
    summary_.removed += static_cast<std::int64_t>(t->removed.size());
    return;
  }
  const Frame& f = std::get<Frame>(item);
  ++summary_.frames;
  if (f.cloud) ++summary_.clouds;
  if (!first_stamp_) first_stamp_ = f.stamp;
  last_stamp_ = f.stamp;
  const std::size_t k = header_.categories.size();
  for (const auto& d : f.detections) {
    ++summary_.detections;
    const bool artifact = d.truth && d.truth->is_artifact();
    if (artifact) ++summary_.artifact_detections;
    const int top = argmax(d.confidences);
    if (d.truth && d.truth->object && d.truth->category) {
      objects_.emplace(*d.truth->object, *d.truth->category);
      const bool correct = header_.categories[static_cast<std::size_t>(top)] == *d.truth->category;
      if (is_small_object_category(*d.truth->category)) {
        ++summary_.small_detections;
        summary_.small_detections_correct += correct;
      } else {
        ++summary_.other_detections;
        summary_.other_detections_correct += correct;
      }
    }
    if (!d.track_id) continue;
    auto& tally = tracks_[*d.track_id];
    if (tally.votes.empty()) {
      tally.votes.assign(k, 0);
      if (d.truth) {
        tally.labelled = true;
        tally.artifact = d.truth->is_artifact();
        if (d.truth->object) tally.object = *d.truth->object;
        if (d.truth->category) tally.category = *d.truth->category;
      }
    }
    ++tally.votes[static_cast<std::size_t>(top)];
    tally.center_sum += d.box.center;
    ++tally.count;
  }
}

void RecordingStatistics::end() {
  if (first_stamp_) summary_.observation_seconds += *last_stamp_ - *first_stamp_;
  summary_.objects += static_cast<std::int64_t>(objects_.size());
  for (const auto& [object, category] : objects_) ++summary_.objects_per_category[category];
  std::map<std::string, std::vector<Eigen::Vector3d>> means;  // object -> mean centre of each track
  // Visit tracks in id order so ties and sums do not depend on hashing.
  std::vector<std::int64_t> ids;
  ids.reserve(tracks_.size());
  for (const auto& [id, t] : tracks_) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  for (const auto id : ids) {
    const auto& t = tracks_.at(id);
    ++summary_.tracks;
    if (!t.labelled) {
      ++summary_.unlabelled_tracks;
      continue;
    }
    if (t.artifact) {
      ++summary_.artifact_tracks;
      continue;
    }
    if (t.category.empty()) continue;
    ++summary_.tracks_per_category[t.category];
    const int vote = static_cast<int>(std::max_element(t.votes.begin(), t.votes.end()) - t.votes.begin());
    const bool correct = header_.categories[static_cast<std::size_t>(vote)] == t.category;
    if (is_small_object_category(t.category)) {
      ++summary_.small_tracks;
      summary_.small_tracks_correct += correct;
    } else {
      ++summary_.other_tracks;
      summary_.other_tracks_correct += correct;
    }
    means[t.object].push_back(t.center_sum / t.count);
  }
  for (const auto& [object, m] : means) {
    for (std::size_t i = 0; i < m.size(); ++i) {
      for (std::size_t j = i + 1; j < m.size(); ++j) {
        summary_.max_track_spread = std::max(summary_.max_track_spread, (m[i] - m[j]).norm());
      }
    }
  }
  tracks_.clear();
  objects_.clear();
}

std::string to_text(const RecordingSummary& s) {
  std::ostringstream o;
  char buf[256];
  o << "recordings: " << s.recordings << "\n";
  std::snprintf(buf, sizeof buf, "frames: %lld (%lld with a cloud), observation: %.1f s\n",
                static_cast<long long>(s.frames), static_cast<long long>(s.clouds), s.observation_seconds);
  o << buf;
  std::snprintf(buf, sizeof buf, "detections: %lld (%lld of artifacts)\n", static_cast<long long>(s.detections),
                static_cast<long long>(s.artifact_detections));
  o << buf;
  std::snprintf(buf, sizeof buf, "objects: %lld, tracks: %lld, artifact tracks: %lld (%.1f %%)",
                static_cast<long long>(s.objects), static_cast<long long>(s.tracks),
                static_cast<long long>(s.artifact_tracks), 100.0 * s.artifact_track_rate());
  o << buf;
  if (s.unlabelled_tracks > 0) o << ", tracks without truth: " << s.unlabelled_tracks;
  o << "\n";
  o << "objects (tracks) per category:";
  for (const auto& [c, n] : s.objects_per_category) {
    auto it = s.tracks_per_category.find(c);
    o << " " << c << " " << n << " (" << (it == s.tracks_per_category.end() ? 0 : it->second) << ")";
  }
  o << "\n";
  std::snprintf(buf, sizeof buf,
                "local top-1 accuracy per track (vote): small objects %.2f %% of %lld, other objects %.2f %% of "
                "%lld, total %.2f %%\n",
                100.0 * s.small_track_accuracy(), static_cast<long long>(s.small_tracks),
                100.0 * s.other_track_accuracy(), static_cast<long long>(s.other_tracks),
                100.0 * s.total_track_accuracy());
  o << buf;
  std::snprintf(buf, sizeof buf, "local top-1 accuracy per detection: small objects %.2f %%, other objects %.2f %%\n",
                100.0 * ratio(s.small_detections_correct, s.small_detections),
                100.0 * ratio(s.other_detections_correct, s.other_detections));
  o << buf;
  std::snprintf(buf, sizeof buf, "largest distance between two tracks of one object: %.3f m\n", s.max_track_spread);
  o << buf;
  o << "fluents: " << s.fluents << ", removed objects: " << s.removed;
  return o.str();
}

}  // namespace anchoring
