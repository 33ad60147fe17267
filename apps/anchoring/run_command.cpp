// anchoring run RECORDING --model MODEL --out DIR: runs the context-aware
// anchoring pipeline over a recording; writes DIR/events.jsonl (every Find,
// Track, Lose, Reacquire, Discover, Destroy and Relabel with the anchor, the
// detection and the scores that decided it) and DIR/world.json (the final
// world model); progress on stderr, a summary on stdout.
#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <variant>

#include "anchoring/anchoring_model.hpp"
#include "anchoring/anchoring_system.hpp"
#include "anchoring/bag/marker_observer.hpp"
#include "anchoring/blackboard_observer.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/replay.hpp"
#include "anchoring/run_driver.hpp"
#include "anchoring/track_evaluation.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "pgm/output_file.hpp"
#include "pgm/run_monitor.hpp"

namespace anchoring_app {
namespace {

// printf to `f`, or nothing when `f` is null.
[[gnu::format(printf, 2, 3)]] void print_to(std::FILE* f, const char* format, ...) {
  if (f == nullptr) return;
  va_list args;
  va_start(args, format);
  std::vfprintf(f, format, args);
  va_end(args);
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run the anchoring pipeline on a recording");
  struct Flags {
    std::string recording, model, out;
    std::string association = "hungarian";
    InferenceFlags inference;
    std::string track_category = "majority-vote";
    bool no_joint = false, no_removal = false, no_track_ids = false;
    int progress_every = 200;
    anchoring::AnchoringOptions options;
    bool replay = false;
    int replay_stride = 1;
    BlackboardFlags blackboard;
    std::string bag;  // --bag: RViz markers of every frame
    std::string json;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  auto& o = flags->options;
  cmd->add_option("recording", flags->recording, "Recording directory")->required();
  cmd->add_option("--model", flags->model, "Model file written by `anchoring train`")->required();
  cmd->add_option("--out,-o", flags->out, "Output directory (events.jsonl, world.json)")->required();
  cmd->add_option("--association", flags->association, "hungarian (Algorithm 1) or nearest-neighbour (Fig. 6)")
      ->capture_default_str();
  cmd->add_option("--threshold", o.association.threshold, "Reacquire when s(x, a) < threshold")->capture_default_str();
  cmd->add_option("--gating-radius", o.gating_radius, "Candidate anchors within this distance of a new object (m)")
      ->capture_default_str();
  cmd->add_option("--context-range", o.context_range, "Scene-graph context range (m); default: the model's");
  add_removal_flags(*cmd, o);
  add_world_model_flags(*cmd, o);
  add_inference_flags(*cmd, flags->inference);
  cmd->add_option("--track-category", flags->track_category, "majority-vote (Section 5.4) or fused-probability")
      ->capture_default_str();
  cmd->add_flag("--no-joint", flags->no_joint, "Skip the CRF: categories from the local recogniser only");
  cmd->add_flag("--no-removal", flags->no_removal, "Skip removed-object detection");
  cmd->add_flag("--no-track-ids", flags->no_track_ids, "Ignore the recogniser's track ids");
  cmd->add_option("--progress-every", flags->progress_every, "Frames between progress lines (0 = none)")
      ->capture_default_str();
  cmd->add_flag("--replay", flags->replay, "Also write DIR/replay.html (visual replay) and DIR/last_frame.png");
  cmd->add_option("--replay-stride", flags->replay_stride, "Frames between replay snapshots")->capture_default_str();
  add_blackboard_flags(*cmd, flags->blackboard);
  cmd->add_option("--bag", flags->bag,
                  "Also write the world model of every frame as RViz markers to this ROS 1 bag "
                  "(docs/anchoring/ros-bags.md)");
  cmd->add_option("--json", flags->json,
                  "Also write the summary as JSON (format anchoring-run) to this file ('-': stdout, instead of the "
                  "text)");
  cmd->add_flag("--quiet,-q", flags->quiet, "No progress lines on stderr");
  cmd->callback([flags] {
    auto opt = flags->options;
    opt.association.method = anchoring::parse_association_method(flags->association);
    opt.inference = inference_spec(flags->inference);
    opt.track_category = anchoring::parse_track_category_rule(flags->track_category);
    opt.joint_recognition = !flags->no_joint;
    opt.detect_removed = !flags->no_removal;
    opt.use_track_ids = !flags->no_track_ids;
    const anchoring::AnchoringModel model = anchoring::read_anchoring_model(flags->model);
    anchoring::RecordingReader reader(flags->recording);
    if (reader.header().categories != model.categories) {
      throw std::runtime_error(reader.file().string() + ":1: categories differ from those of the model " +
                               flags->model);
    }
    anchoring::AnchoringSystem system(model, opt, reader.header().camera);
    {
      // Refused before any work: an output that would overwrite an input.
      const std::vector<std::filesystem::path> inputs{reader.file(), flags->model};
      const std::filesystem::path dir(flags->out);
      for (const char* name : {"events.jsonl", "world.json", "replay.html", "last_frame.png"}) {
        pgm::ensure_not_an_input(dir / name, inputs);
      }
      if (!flags->blackboard.path.empty()) pgm::ensure_not_an_input(flags->blackboard.path, inputs);
      if (!flags->bag.empty()) pgm::ensure_not_an_input(flags->bag, inputs);
      if (!flags->json.empty() && flags->json != "-") pgm::ensure_not_an_input(flags->json, inputs);
    }
    std::filesystem::create_directories(flags->out);
    pgm::remove_stale_temporaries(flags->out);
    pgm::OutputFile events(std::filesystem::path(flags->out) / "events.jsonl");
    anchoring::TrackEvaluator evaluator(model.categories);
    std::optional<anchoring::ReplayRecorder> replay;
    if (flags->replay) {
      anchoring::ReplayOptions ro;
      ro.frame_stride = flags->replay_stride;
      ro.context_range = system.context_range();
      ro.title = "anchoring replay: " + reader.header().scene;
      replay.emplace(model.categories, reader.header().camera, ro);
    }
    auto blackboard = open_blackboard(flags->blackboard);
    const pgm::Stopwatch watch;
    auto elapsed = [&] { return watch.seconds(); };
    anchoring::EventLogObserver log(events.stream(), model.categories);
    anchoring::CallbackObserver per_frame(
        [&](std::int64_t index, const anchoring::Frame& frame, const anchoring::FrameResult& r,
            const anchoring::AnchoringSystem& s) {
          if (replay) replay->add(index, frame, r, s.world());
          evaluator.add(frame, r);
          const long frames = static_cast<long>(index + 1);
          if (!flags->quiet && flags->progress_every > 0 && frames % flags->progress_every == 0) {
            std::fprintf(stderr, "run: frame %ld (stamp %.1f s), %d anchors, %.1f s\n", frames, frame.stamp,
                         s.world().size(), elapsed());
          }
        },
        [&](const anchoring::FluentLine&, const std::vector<anchoring::Event>& found,
            const anchoring::AnchoringSystem&) {
          if (replay) replay->add_events(found);
        });
    std::vector<anchoring::RunObserver*> observers{&log, &per_frame};
    std::optional<anchoring::BlackboardObserver> board;
    if (blackboard) observers.push_back(&board.emplace(*blackboard));
    std::optional<anchoring::bag::MarkerBagObserver> markers;
    if (!flags->bag.empty()) {
      anchoring::bag::MarkerBagOptions mo;
      mo.context_range = system.context_range();
      observers.push_back(&markers.emplace(flags->bag, model.categories, reader.header().camera, mo));
    }
    const anchoring::RunStatistics stats = anchoring::run_recording(reader, system, observers);
    if (markers) {
      markers->close();
      std::fprintf(stderr, "run: wrote %s (%lld messages of RViz markers and transforms)\n", flags->bag.c_str(),
                   static_cast<long long>(markers->messages()));
    }
    const long frames = stats.frames;
    events.commit();
    {
      pgm::OutputFile world(std::filesystem::path(flags->out) / "world.json");
      world.stream() << anchoring::to_json(system.world()).dump(1) << '\n';
      world.commit();
    }
    // The summary goes to stdout unless --json - takes it.
    std::FILE* text = flags->json == "-" ? nullptr : stdout;
    print_to(text, "frames: %ld, detections: %ld, clouds: %ld, anchors at the end: %d\n", frames, stats.detections,
             stats.clouds, system.world().size());
    print_to(text, "events:");
    for (auto k : anchoring::kEventKinds) print_to(text, " %s %ld", anchoring::to_string(k).c_str(), log.count(k));
    print_to(text, "\n");
    const anchoring::TrackEvaluationReport rep = evaluator.report();
    if (rep.tracks > 0) {
      print_to(
          text,
          "per-track category accuracy (%d tracks): system (vote) %.2f %%, system (fused) %.2f %%, local %.2f %%\n",
          rep.tracks, 100 * rep.crf_vote.accuracy(), 100 * rep.crf_fused.accuracy(), 100 * rep.local_vote.accuracy());
      print_to(text, "  small objects (%d tracks): system %.2f %%, local %.2f %%\n", rep.crf_vote_small.total,
               100 * rep.crf_vote_small.accuracy(), 100 * rep.local_vote_small.accuracy());
      print_to(text, "association: %d true objects, %.2f anchors per object (max %d), %d anchors shared by objects\n",
               rep.true_objects, rep.anchors_per_object_mean, rep.anchors_per_object_max,
               rep.objects_sharing_an_anchor);
    }
    print_to(text, "pipeline: %.3f ms per frame (without reading), total %.1f s\n",
             frames > 0 ? 1e3 * stats.pipeline_seconds / frames : 0.0, elapsed());
    print_to(text, "written: %s/events.jsonl, %s/world.json\n", flags->out.c_str(), flags->out.c_str());
    if (replay) {
      const std::filesystem::path dir(flags->out);
      replay->write_html(dir / "replay.html");
      replay->write_png(dir / "last_frame.png");
      print_to(text, "written: %s, %s\n", (dir / "replay.html").c_str(), (dir / "last_frame.png").c_str());
    }
    if (blackboard) print_to(text, "written: %s (blackboard)\n", flags->blackboard.path.c_str());
    if (!flags->json.empty()) {
      nlohmann::ordered_json doc = json_output::document("anchoring-run", 1);
      doc["recording"] = flags->recording;
      doc["model"] = flags->model;
      doc["out"] = flags->out;
      doc["method"] = pgm::to_string(opt.inference.method());
      doc["frames"] = frames;
      doc["detections"] = stats.detections;
      doc["clouds"] = stats.clouds;
      doc["anchors"] = system.world().size();
      nlohmann::ordered_json counts = nlohmann::ordered_json::object();
      for (auto k : anchoring::kEventKinds) counts[anchoring::to_string(k)] = log.count(k);
      doc["events"] = std::move(counts);
      if (rep.tracks > 0) {
        doc["tracks"] = {{"tracks", rep.tracks},
                         {"system_vote_accuracy", rep.crf_vote.accuracy()},
                         {"system_fused_accuracy", rep.crf_fused.accuracy()},
                         {"local_accuracy", rep.local_vote.accuracy()},
                         {"small_tracks", rep.crf_vote_small.total},
                         {"small_system_accuracy", rep.crf_vote_small.accuracy()},
                         {"small_local_accuracy", rep.local_vote_small.accuracy()}};
        doc["association"] = {{"true_objects", rep.true_objects},
                              {"anchors_per_object_mean", rep.anchors_per_object_mean},
                              {"anchors_per_object_max", rep.anchors_per_object_max},
                              {"objects_sharing_an_anchor", rep.objects_sharing_an_anchor}};
      } else {
        doc["tracks"] = nullptr;
        doc["association"] = nullptr;
      }
      doc["pipeline_ms_per_frame"] = frames > 0 ? 1e3 * stats.pipeline_seconds / frames : 0.0;
      doc["seconds"] = elapsed();
      nlohmann::ordered_json written = nlohmann::ordered_json::array();
      const std::filesystem::path dir(flags->out);
      written.push_back((dir / "events.jsonl").string());
      written.push_back((dir / "world.json").string());
      if (replay) {
        written.push_back((dir / "replay.html").string());
        written.push_back((dir / "last_frame.png").string());
      }
      doc["written"] = std::move(written);
      doc["blackboard"] = blackboard ? nlohmann::ordered_json(flags->blackboard.path) : nlohmann::ordered_json(nullptr);
      json_output::write(flags->json, doc);
    }
  });
}

}  // namespace anchoring_app
