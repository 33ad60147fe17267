// anchoring inspect RECORDING...: validates recordings and prints their
// statistics (a dataset directory of recordings is inspected as a whole).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "anchoring/recording_reader.hpp"
#include "anchoring/recording_statistics.hpp"
#include "commands.hpp"
#include "json_output.hpp"

namespace anchoring_app {

namespace {

double ratio(std::int64_t part, std::int64_t whole) { return whole > 0 ? static_cast<double>(part) / whole : 0.0; }

// The figures of to_text(summary) by stable keys (docs/json-output.md).
nlohmann::ordered_json summary_json(const anchoring::RecordingSummary& s) {
  nlohmann::ordered_json j;
  j["recordings"] = s.recordings;
  j["frames"] = s.frames;
  j["clouds"] = s.clouds;
  j["observation_seconds"] = s.observation_seconds;
  j["detections"] = s.detections;
  j["artifact_detections"] = s.artifact_detections;
  j["objects"] = s.objects;
  j["tracks"] = s.tracks;
  j["artifact_tracks"] = s.artifact_tracks;
  j["artifact_track_rate"] = s.artifact_track_rate();
  j["unlabelled_tracks"] = s.unlabelled_tracks;
  nlohmann::ordered_json per_category = nlohmann::ordered_json::object();
  for (const auto& [c, n] : s.objects_per_category) {
    const auto it = s.tracks_per_category.find(c);
    per_category[c] = {{"objects", n}, {"tracks", it == s.tracks_per_category.end() ? 0 : it->second}};
  }
  j["categories"] = std::move(per_category);
  j["local_track_accuracy"] = {{"small", s.small_track_accuracy()},
                               {"small_tracks", s.small_tracks},
                               {"other", s.other_track_accuracy()},
                               {"other_tracks", s.other_tracks},
                               {"total", s.total_track_accuracy()}};
  j["local_detection_accuracy"] = {{"small", ratio(s.small_detections_correct, s.small_detections)},
                                   {"small_detections", s.small_detections},
                                   {"other", ratio(s.other_detections_correct, s.other_detections)},
                                   {"other_detections", s.other_detections}};
  j["max_track_spread"] = s.max_track_spread;
  j["fluents"] = s.fluents;
  j["removed"] = s.removed;
  return j;
}

}  // namespace

void add_inspect_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "Validate recordings and print their statistics");
  struct Flags {
    std::vector<std::string> paths;
    bool load_clouds = false;
    bool no_cloud_check = false;
    std::string json;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  cmd->add_option("RECORDING", flags->paths, "Recording directories, or a directory of recordings")->required();
  cmd->add_flag("--load-clouds", flags->load_clouds, "Also read every cloud completely");
  cmd->add_flag("--no-cloud-check", flags->no_cloud_check,
                "Do not check that referenced clouds exist and fit the camera");
  cmd->add_option("--json", flags->json,
                  "Also write the statistics as JSON (format anchoring-inspect) to this file ('-': stdout, instead "
                  "of the text)");
  cmd->add_flag("--quiet,-q", flags->quiet, "No line per recording on stderr");
  cmd->callback([flags] {
    std::vector<std::filesystem::path> recordings;
    for (const auto& p : flags->paths) {
      const std::filesystem::path dir(p);
      if (std::filesystem::exists(dir / "recording.jsonl") || !std::filesystem::is_directory(dir)) {
        recordings.push_back(dir);
        continue;
      }
      std::vector<std::filesystem::path> inner;
      for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (std::filesystem::exists(e.path() / "recording.jsonl")) inner.push_back(e.path());
      }
      std::sort(inner.begin(), inner.end());
      if (inner.empty()) recordings.push_back(dir);  // the reader reports what is missing
      recordings.insert(recordings.end(), inner.begin(), inner.end());
    }
    if (!flags->json.empty() && flags->json != "-") {
      std::vector<std::filesystem::path> inputs;
      for (const auto& dir : recordings) inputs.push_back(anchoring::recording_file(dir));
      pgm::ensure_not_an_input(flags->json, inputs);
    }
    nlohmann::ordered_json checked = nlohmann::ordered_json::array();
    anchoring::RecordingStatistics stats;
    anchoring::RecordingReaderOptions options;
    options.check_clouds = !flags->no_cloud_check;
    for (const auto& dir : recordings) {
      anchoring::RecordingReader reader(dir, options);
      stats.begin(reader.header());
      while (auto item = reader.next()) {
        if (flags->load_clouds) {
          if (const auto* f = std::get_if<anchoring::Frame>(&*item); f && f->cloud) reader.load_cloud(*f);
        }
        stats.add(*item);
      }
      stats.end();
      if (!flags->quiet) std::cerr << "inspect: " << dir.string() << ": ok (" << reader.line_number() << " lines)\n";
      checked.push_back({{"path", dir.string()}, {"lines", reader.line_number()}});
    }
    const anchoring::RecordingSummary summary = stats.summary();
    if (flags->json != "-") std::cout << anchoring::to_text(summary) << '\n';
    if (!flags->json.empty()) {
      nlohmann::ordered_json doc = json_output::document("anchoring-inspect", 1);
      doc["recordings"] = std::move(checked);
      doc["summary"] = summary_json(summary);
      json_output::write(flags->json, doc);
    }
  });
}

}  // namespace anchoring_app
