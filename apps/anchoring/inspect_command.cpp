// anchoring inspect RECORDING...: validates recordings and prints their
// statistics (a dataset directory of recordings is inspected as a whole).
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "anchoring/recording_reader.hpp"
#include "anchoring/recording_statistics.hpp"
#include "commands.hpp"

namespace anchoring_app {

void add_inspect_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "Validate recordings and print their statistics");
  struct Flags {
    std::vector<std::string> paths;
    bool load_clouds = false;
    bool no_cloud_check = false;
  };
  auto flags = std::make_shared<Flags>();
  cmd->add_option("RECORDING", flags->paths, "Recording directories, or a directory of recordings")->required();
  cmd->add_flag("--load-clouds", flags->load_clouds, "Also read every cloud completely");
  cmd->add_flag("--no-cloud-check", flags->no_cloud_check, "Do not check that referenced clouds exist and fit the camera");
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
      std::cerr << "inspect: " << dir.string() << ": ok (" << reader.line_number() << " lines)\n";
    }
    std::cout << anchoring::to_text(stats.summary()) << '\n';
  });
}

}  // namespace anchoring_app
