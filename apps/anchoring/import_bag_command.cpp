// anchoring import-bag BAG --out RECORDING_DIR: a ROS 1 bag as a recording
// (format v1); topics, frames and conventions in docs/anchoring/ros-bags.md.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "anchoring/bag/bag_import.hpp"
#include "bag_topic_flags.hpp"
#include "commands.hpp"

namespace anchoring_app {

void add_import_bag_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("import-bag", "Read a ROS 1 bag into a recording directory (format v1)");
  struct Flags {
    std::string bag, out, scene;
    std::vector<std::string> categories;
    double min_depth = 0, max_depth = 0;
    bool quiet = false;
    anchoring::bag::ImportOptions options;
  };
  auto flags = std::make_shared<Flags>();
  auto& o = flags->options;
  cmd->add_option("bag", flags->bag, "The bag (.bag)")->required();
  cmd->add_option("--out,-o", flags->out,
                  "Recording directory to write (new or empty; --force replaces a recording in it)")
      ->required();
  add_bag_topic_flags(*cmd, o.topics);
  cmd->add_option("--map-frame", o.map_frame, "Fixed frame of the recording (z up)")->capture_default_str();
  cmd->add_option("--camera-frame", o.camera_frame,
                  "Camera optical frame; default: the frame of the camera info or the clouds, else 'camera'");
  auto* scene = cmd->add_option("--scene", flags->scene,
                                "Scene name; default: the recording topic's header, else the bag's file name");
  auto* categories =
      cmd->add_option("--categories", flags->categories,
                      "Category names in order, comma-separated; default: the recording topic's header, else the "
                      "names in the detection texts in order of appearance")
          ->delimiter(',');
  auto* min_depth = cmd->add_option("--min-depth", flags->min_depth,
                                    "Camera depth range (m); default: the recording topic's header, else 0.3");
  auto* max_depth = cmd->add_option("--max-depth", flags->max_depth,
                                    "Camera depth range (m); default: the recording topic's header, else 4.0");
  cmd->add_option("--sync-tolerance", o.sync_tolerance,
                  "A cloud or table belongs to the frame within this many seconds of its stamp")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--tf-tolerance", o.tf_tolerance,
                  "Seconds a pose may be taken from before the first or after the last transform")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--untracked-namespace", o.untracked_namespace,
                  "Marker namespace of detections without a track id (all others: marker id = track id)")
      ->capture_default_str();
  cmd->add_flag("--force", o.force, "Replace a recording already in --out");
  cmd->add_flag("--quiet,-q", flags->quiet, "No progress lines on stderr");
  cmd->callback([flags, scene, categories, min_depth, max_depth] {
    auto o = flags->options;
    if (*scene) o.scene = flags->scene;
    if (*categories) o.categories = flags->categories;
    if (*min_depth) o.min_depth = flags->min_depth;
    if (*max_depth) o.max_depth = flags->max_depth;
    if (!flags->quiet) {
      o.progress = [](const anchoring::bag::BagProgress& p) {
        std::fprintf(stderr, "import-bag: %lld of %lld messages (%.0f %%), %.1f s\n", static_cast<long long>(p.done),
                     static_cast<long long>(p.total), p.total > 0 ? 100.0 * p.done / p.total : 100.0, p.seconds);
      };
    }
    const auto s = anchoring::bag::import_bag(flags->bag, flags->out, o);
    std::printf("imported: %lld frames, %lld detections, %lld clouds, %lld tables, %lld fluents, %lld truth lines\n",
                static_cast<long long>(s.frames), static_cast<long long>(s.detections),
                static_cast<long long>(s.clouds), static_cast<long long>(s.tables), static_cast<long long>(s.fluents),
                static_cast<long long>(s.truth_lines));
    std::printf("scene: %s, %zu categories, camera frame: %s\n", s.scene.c_str(), s.categories.size(),
                s.camera_frame.c_str());
    if (s.clouds_without_frame > 0) {
      std::printf("skipped: %lld clouds with no detection message at their stamp\n",
                  static_cast<long long>(s.clouds_without_frame));
    }
    std::printf("written: %s\n", flags->out.c_str());
  });
}

}  // namespace anchoring_app
