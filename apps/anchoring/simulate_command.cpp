// anchoring simulate --out DIR [--scenes N] [--seed S] [options]: writes a
// simulated dataset like the paper's (docs/anchoring/simulator.md).
#include <cstdio>
#include <iostream>

#include "anchoring/simulator.hpp"
#include "commands.hpp"
#include "pgm/run_monitor.hpp"

namespace anchoring_app {

void add_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Write simulated recordings of restaurant-table scenes (one per scene)");
  struct Flags {
    std::string out;
    anchoring::SimulatorOptions options;
    int width = 160;
    int height = 120;
    bool no_clouds = false;
    bool force = false;
    std::string table_shape = "mixed";
    std::vector<double> table_yaw;
    std::vector<double> table_offset;
    std::vector<double> table_distance;
    std::vector<double> camera_height;
    std::string category_order = "default";
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  auto& o = flags->options;
  cmd->add_flag("--quiet,-q", flags->quiet, "No progress lines on stderr");
  cmd->add_option("--out,-o", flags->out,
                  "Output directory (receives simulation.json, scene_01/, scene_02/, ...); "
                  "must be new or empty unless --force")
      ->required();
  cmd->add_flag(
      "--force", flags->force,
      "Replace a previous simulator output in --out (only what the simulator wrote; anything else is refused)");
  cmd->add_option("--scenes", o.scenes, "Number of scenes")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Random seed (same seed, same dataset)")->capture_default_str();
  cmd->add_option("--width", flags->width, "Camera width in pixels (640 x 480 intrinsics scaled)")
      ->capture_default_str();
  cmd->add_option("--height", flags->height, "Camera height in pixels")->capture_default_str();
  cmd->add_option("--cloud-every", o.cloud_every, "Write a cloud on every N-th frame (0 = never)")
      ->capture_default_str();
  cmd->add_flag("--no-clouds", flags->no_clouds, "Write no clouds");
  cmd->add_option("--frame-period", o.frame_period, "Seconds between frames")->capture_default_str();
  cmd->add_option("--dwell-time", o.dwell_time, "Seconds at each observation stop")->capture_default_str();
  cmd->add_option("--min-stops", o.min_stops, "Fewest observation stops per scene")->capture_default_str();
  cmd->add_option("--max-stops", o.max_stops, "Most observation stops per scene")->capture_default_str();
  cmd->add_option("--min-place-settings", o.min_place_settings, "Fewest place settings per table")
      ->capture_default_str();
  cmd->add_option("--max-place-settings", o.max_place_settings, "Most place settings per table")->capture_default_str();
  cmd->add_option("--objects", o.objects_per_table,
                  "Objects on each table: N in [1, " + std::to_string(anchoring::kMaxObjectsPerTable) +
                      "] exactly (the table setting cut after N, or extra objects scattered on the free table "
                      "top; crowded tables), 0 = as the place settings and shared items give")
      ->capture_default_str();
  cmd->add_option("--small-accuracy", o.small_accuracy, "Local top-1 accuracy per track on fork, knife, spoon")
      ->capture_default_str();
  cmd->add_option("--other-accuracy", o.other_accuracy, "Local top-1 accuracy per track on the other categories")
      ->capture_default_str();
  cmd->add_option("--artifact-rate", o.artifact_rate, "Fraction of tracks that are artifacts")->capture_default_str();
  cmd->add_option("--truth-rank-bias", o.truth_rank_bias,
                  "In [0, 1]: how much a wrongly recognised track favours its true category as second choice "
                  "(0 = its rank among the wrong categories is uniform)")
      ->capture_default_str();
  cmd->add_option("--category-order", flags->category_order,
                  "Order of the categories in the headers: default (the paper's) or permuted (drawn from the seed)")
      ->check(CLI::IsMember({"default", "paper", "permuted"}))
      ->capture_default_str();
  cmd->add_option("--localization-error,--localisation-error", o.localization_error,
                  "Localisation translation error per stop: radius (m) of the disc it is uniform in")
      ->capture_default_str();
  cmd->add_option("--localization-yaw-error,--localisation-yaw-error", o.localization_yaw_error,
                  "Localisation yaw error per stop: uniform in +-this (rad)")
      ->capture_default_str();
  cmd->add_option("--table-shape", flags->table_shape, "Table shapes: mixed, rectangular or round")
      ->check(CLI::IsMember({"mixed", "rectangular", "round"}))
      ->capture_default_str();
  cmd->add_option("--table-yaw", flags->table_yaw,
                  "Table yaw in radians: A (fixed) or A,B (uniform in [A, B]); default uniform in [-pi, pi]")
      ->expected(1, 2)
      ->delimiter(',');
  auto* offset = cmd->add_option("--table-offset", flags->table_offset,
                                 "Table centre X,Y in the map (m); default uniform in [2, 6] x [2, 6]")
                     ->expected(2)
                     ->delimiter(',');
  cmd->add_option("--table-distance", flags->table_distance,
                  "Table centre at distance D, or uniform in [D1, D2], from the map origin (m), in a random direction")
      ->expected(1, 2)
      ->delimiter(',')
      ->excludes(offset);
  cmd->add_option("--camera-height", flags->camera_height,
                  "Camera height above the floor (m): H (fixed) or H1,H2 (uniform per stop); default 1.05,1.3")
      ->expected(1, 2)
      ->delimiter(',');
  cmd->add_flag("--whole-table-view", o.whole_table_view,
                "Place each stop's camera so that every object (and the table top when it fits) is in view");
  cmd->add_option("--position-noise", o.position_noise, "Detection centre noise, std dev (m)")->capture_default_str();
  cmd->add_option("--depth-noise", o.depth_noise, "Scale of the depth noise model (0 = none)")->capture_default_str();
  cmd->add_option("--dropout", o.dropout, "Probability that a measured pixel is NaN")->capture_default_str();
  cmd->add_option("--miss-probability", o.miss_probability,
                  "Probability that a tracked object is not reported in a frame")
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
    opt.table_shape = anchoring::parse_table_shape(flags->table_shape);
    opt.category_order = anchoring::parse_category_order(flags->category_order);
    if (!flags->table_yaw.empty()) {
      opt.table_min_yaw = flags->table_yaw.front();
      opt.table_max_yaw = flags->table_yaw.back();
    }
    if (!flags->camera_height.empty()) {
      opt.min_camera_height = flags->camera_height.front();
      opt.max_camera_height = flags->camera_height.back();
    }
    if (!flags->table_offset.empty()) {
      opt.table_placement = anchoring::TablePlacement::kBox;
      opt.table_min_center = opt.table_max_center = Eigen::Vector2d(flags->table_offset[0], flags->table_offset[1]);
    }
    if (!flags->table_distance.empty()) {
      opt.table_placement = anchoring::TablePlacement::kDistance;
      opt.table_min_distance = flags->table_distance.front();
      opt.table_max_distance = flags->table_distance.back();
    }
    opt.validate();
    const pgm::Stopwatch watch;
    const auto summary = anchoring::simulate_dataset(
        opt, flags->out,
        [&](int done, int total, const anchoring::SimulatedRecording& rec) {
          if (flags->quiet) return;
          const double s = watch.seconds();
          std::fprintf(stderr, "simulate: scene %d/%d (%s: %zu objects, %lld frames, %lld tracks) %.1f s\n", done,
                       total, rec.scene.name.c_str(), rec.scene.objects.size(),
                       static_cast<long long>(rec.summary.frames), static_cast<long long>(rec.summary.tracks), s);
        },
        flags->force ? anchoring::ExistingOutput::kReplacePrevious : anchoring::ExistingOutput::kRefuse);
    const double s = watch.seconds();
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
