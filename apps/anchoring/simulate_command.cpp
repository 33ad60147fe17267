// anchoring simulate --out DIR [--scenes N] [--seed S] [options]: writes a
// simulated dataset like the paper's (docs/anchoring/simulator.md).
#include <chrono>
#include <cstdio>
#include <iostream>

#include "anchoring/simulator.hpp"
#include "commands.hpp"

namespace anchoring_app {

void add_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Write simulated recordings of restaurant-table scenes (one per scene)");
  struct Flags {
    std::string out;
    anchoring::SimulatorOptions options;
    int width = 160;
    int height = 120;
    bool no_clouds = false;
  };
  auto flags = std::make_shared<Flags>();
  auto& o = flags->options;
  cmd->add_option("--out", flags->out, "Output directory (receives scene_01/, scene_02/, ...)")->required();
  cmd->add_option("--scenes", o.scenes, "Number of scenes")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Random seed (same seed, same dataset)")->capture_default_str();
  cmd->add_option("--width", flags->width, "Camera width in pixels (640 x 480 intrinsics scaled)")->capture_default_str();
  cmd->add_option("--height", flags->height, "Camera height in pixels")->capture_default_str();
  cmd->add_option("--cloud-every", o.cloud_every, "Write a cloud on every N-th frame (0 = never)")->capture_default_str();
  cmd->add_flag("--no-clouds", flags->no_clouds, "Write no clouds");
  cmd->add_option("--frame-period", o.frame_period, "Seconds between frames")->capture_default_str();
  cmd->add_option("--dwell-time", o.dwell_time, "Seconds at each observation stop")->capture_default_str();
  cmd->add_option("--min-stops", o.min_stops, "Fewest observation stops per scene")->capture_default_str();
  cmd->add_option("--max-stops", o.max_stops, "Most observation stops per scene")->capture_default_str();
  cmd->add_option("--min-place-settings", o.min_place_settings, "Fewest place settings per table")->capture_default_str();
  cmd->add_option("--max-place-settings", o.max_place_settings, "Most place settings per table")->capture_default_str();
  cmd->add_option("--small-accuracy", o.small_accuracy, "Local top-1 accuracy per track on fork, knife, spoon")
      ->capture_default_str();
  cmd->add_option("--other-accuracy", o.other_accuracy, "Local top-1 accuracy per track on the other categories")
      ->capture_default_str();
  cmd->add_option("--artifact-rate", o.artifact_rate, "Fraction of tracks that are artifacts")->capture_default_str();
  cmd->add_option("--localization-error", o.localization_error, "Max localisation translation error per stop (m)")
      ->capture_default_str();
  cmd->add_option("--localization-yaw-error", o.localization_yaw_error, "Max localisation yaw error per stop (rad)")
      ->capture_default_str();
  cmd->add_option("--position-noise", o.position_noise, "Detection centre noise, std dev (m)")->capture_default_str();
  cmd->add_option("--depth-noise", o.depth_noise, "Scale of the depth noise model (0 = none)")->capture_default_str();
  cmd->add_option("--dropout", o.dropout, "Probability that a measured pixel is NaN")->capture_default_str();
  cmd->add_option("--miss-probability", o.miss_probability, "Probability that a tracked object is not reported in a frame")
      ->capture_default_str();
  cmd->add_option("--removals", o.removals, "Objects removed per scene while the robot looks elsewhere")
      ->capture_default_str();
  cmd->add_option("--fluents", o.fluents, "Objects per scene announced as external fluents")->capture_default_str();
  cmd->callback([flags] {
    auto opt = flags->options;
    const double sx = flags->width / 640.0, sy = flags->height / 480.0;
    opt.camera.width = flags->width;
    opt.camera.height = flags->height;
    opt.camera.fx = 525.0 * sx;
    opt.camera.fy = 525.0 * sy;
    opt.camera.cx = flags->width / 2.0 - 0.5;
    opt.camera.cy = flags->height / 2.0 - 0.5;
    if (flags->no_clouds) opt.cloud_every = 0;
    opt.validate();
    const auto t0 = std::chrono::steady_clock::now();
    const auto summary = anchoring::simulate_dataset(
        opt, flags->out, [&](int done, int total, const anchoring::SimulatedRecording& rec) {
          const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          std::fprintf(stderr, "simulate: scene %d/%d (%s: %zu objects, %lld frames, %lld tracks) %.1f s\n", done, total,
                       rec.scene.name.c_str(), rec.scene.objects.size(), static_cast<long long>(rec.summary.frames),
                       static_cast<long long>(rec.summary.tracks), s);
        });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::error_code ec;
    std::uintmax_t bytes = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(flags->out, ec)) {
      if (e.is_regular_file(ec)) bytes += e.file_size(ec);
    }
    std::cout << anchoring::to_text(summary) << '\n';
    std::printf("written: %s, %.1f MB in %.1f s\n", flags->out.c_str(), static_cast<double>(bytes) / 1e6, s);
  });
}

}  // namespace anchoring_app
