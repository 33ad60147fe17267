// anchoring export-bag RECORDING --out BAG: a recording (format v1) as a ROS 1
// bag, the inverse of import-bag (docs/anchoring/ros-bags.md).
#include <cstdio>
#include <memory>
#include <string>

#include "anchoring/bag/bag_export.hpp"
#include "bag_topic_flags.hpp"
#include "commands.hpp"

namespace anchoring_app {

void add_export_bag_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("export-bag", "Write a recording directory as a ROS 1 bag");
  struct Flags {
    std::string recording, out, compression = "none";
    bool quiet = false, no_recording_topic = false;
    anchoring::bag::ExportOptions options;
  };
  auto flags = std::make_shared<Flags>();
  auto& o = flags->options;
  cmd->add_option("recording", flags->recording, "Recording directory")->required();
  cmd->add_option("--out,-o", flags->out, "The bag to write (replaced when it exists)")->required();
  add_bag_topic_flags(*cmd, o.topics);
  cmd->add_option("--map-frame", o.map_frame, "Fixed frame of the recording")->capture_default_str();
  cmd->add_option("--camera-frame", o.camera_frame, "Camera optical frame")->capture_default_str();
  cmd->add_option("--compression", flags->compression, "Chunk compression")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "bz2", "lz4"}));
  cmd->add_option("--time-offset", o.time_offset, "Seconds added to every stamp (ROS time is never negative)")
      ->capture_default_str();
  cmd->add_flag("--no-recording-topic", flags->no_recording_topic,
                "Leave out the recording topic (header, fluents, ground truth): standard messages only");
  cmd->add_flag("--quiet,-q", flags->quiet, "No progress lines on stderr");
  cmd->callback([flags] {
    auto o = flags->options;
    o.compression = anchoring::bag::parse_bag_compression(flags->compression);
    o.recording_topic = !flags->no_recording_topic;
    if (!flags->quiet) {
      o.progress = [](const anchoring::bag::BagProgress& p) {
        if (p.total == 0) {
          std::fprintf(stderr, "export-bag: %lld lines, %.1f s\n", static_cast<long long>(p.done), p.seconds);
        }
      };
    }
    const auto s = anchoring::bag::export_bag(flags->recording, flags->out, o);
    std::printf("exported: %lld frames, %lld clouds, %lld messages\n", static_cast<long long>(s.frames),
                static_cast<long long>(s.clouds), static_cast<long long>(s.messages));
    std::printf("written: %s\n", flags->out.c_str());
  });
}

}  // namespace anchoring_app
