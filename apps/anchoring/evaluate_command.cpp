// anchoring evaluate DATASET_DIR --out DIR: the experiments of Section 5
// (leave-one-scene-out cross-validation, anchoring/evaluation.hpp); writes
// DIR/results.json (every figure by stable keys), DIR/report.md (the tables,
// the figures, the command and the options), DIR/confusion.png (Fig. 12),
// DIR/similarity.png (Fig. 11) and DIR/events/<scene>.jsonl. The library
// writes them: anchoring/evaluation_report.hpp the text files,
// anchoring/evaluation_figures.hpp the images.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "pgm/output_file.hpp"
#include "pgm/run_monitor.hpp"
#include "anchoring/evaluation.hpp"
#include "anchoring/evaluation_figures.hpp"
#include "anchoring/evaluation_report.hpp"
#include "anchoring/recording_reader.hpp"
#include "cli_main.hpp"
#include "commands.hpp"
#include "json_output.hpp"

namespace anchoring_app {

void add_evaluate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("evaluate", "Leave-one-scene-out evaluation of Section 5 (Tables 4-7, Figs. 11-12)");
  struct Flags {
    std::string dataset, out;
    std::string feature_set = "a";
    std::string association = "hungarian";
    InferenceFlags inference;
    std::string track_category = "majority-vote";
    CrfObjectiveFlags objective;
    anchoring::EvaluationOptions options;
    std::string command;
    std::string json;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  auto& o = flags->options;
  cmd->add_option("dataset", flags->dataset, "Dataset directory (one sub-directory per recording)")->required();
  cmd->add_option("--out,-o", flags->out, "Output directory")->required();
  cmd->add_option("--feature-set", flags->feature_set, "Similarity features of the system's SVM: a, b, c, d")
      ->capture_default_str()
      ->check(cli_main::accepted_by(features::parse_similarity_feature_set, "a|b|c|d"));
  cmd->add_option("--max-scenes", o.max_scenes, "Use only the first N scenes (0 = all)")->capture_default_str();
  cmd->add_option("--frame-stride", o.training.data.frame_stride, "Every N-th frame is a CRF training graph")
      ->capture_default_str();
  cmd->add_option("--context-range", o.training.data.context_range, "Context range of the scene graphs (m)")
      ->capture_default_str();
  cmd->add_option("--svm-c", o.training.similarity.c, "SVM cost parameter C")->capture_default_str();
  cmd->add_option("--max-evaluations", o.training.trainer.max_evaluations, "Objective evaluations of the CRF optimiser")
      ->capture_default_str();
  cmd->add_option("--threads", o.training.objective.num_threads, "Worker threads of the CRF objective (0 = all cores)")
      ->capture_default_str();
  cmd->add_option("--association", flags->association, "hungarian or nearest-neighbour")->capture_default_str();
  cmd->add_option("--threshold", o.system.association.threshold, "Reacquire when s(x, a) < threshold")
      ->capture_default_str();
  add_inference_flags(*cmd, flags->inference);
  cmd->add_option("--track-category", flags->track_category, "majority-vote (Section 5.4) or fused-probability")
      ->capture_default_str();
  add_crf_objective_flags(*cmd, flags->objective);
  add_removal_flags(*cmd, o.system);
  add_world_model_flags(*cmd, o.system);
  cmd->add_option("--json", flags->json,
                  "Also write DIR/results.json's document (format anchoring-evaluation) to this file ('-': stdout, "
                  "instead of the summary)");
  cmd->add_flag("--quiet,-q", flags->quiet, "No progress lines on stderr");
  cmd->callback([flags, cmd] {
    auto opt = flags->options;
    opt.training.data.feature_set = features::parse_similarity_feature_set(flags->feature_set);
    opt.training.data.gating_radius = opt.system.gating_radius;
    opt.system.association.method = anchoring::parse_association_method(flags->association);
    opt.system.inference = inference_spec(flags->inference);
    opt.system.track_category = anchoring::parse_track_category_rule(flags->track_category);
    apply_crf_objective_flags(flags->objective, opt.training);
    if (!flags->json.empty() && flags->json != "-") {
      // Refused before any work: a --json file that is one of the recordings.
      std::vector<std::filesystem::path> inputs;
      std::error_code ec;
      for (const auto& e : std::filesystem::directory_iterator(flags->dataset, ec)) {
        inputs.push_back(anchoring::recording_file(e.path()));
      }
      pgm::ensure_not_an_input(flags->json, inputs);
    }
    const std::filesystem::path out(flags->out);
    std::filesystem::create_directories(out);
    opt.events_dir = out / "events";
    const pgm::Stopwatch watch;
    auto elapsed = [&] { return watch.seconds(); };
    opt.training.trainer.callback = [&](const pgm::TrainingProgress& p) {
      if (!flags->quiet && p.evaluation % 50 == 0) {
        std::fprintf(stderr, "evaluate:   CRF evaluation %d, objective %.6g, %.1f s\n", p.evaluation, p.objective,
                     elapsed());
      }
      return true;
    };
    const anchoring::EvaluationResults r =
        anchoring::run_evaluation(flags->dataset, opt, [&](const std::string& m, int, int) {
          if (!flags->quiet) std::fprintf(stderr, "evaluate: %s (%.1f s)\n", m.c_str(), elapsed());
        });
    const nlohmann::json options = {
        {"feature_set", flags->feature_set},
        {"max_scenes", opt.max_scenes},
        {"frame_stride", opt.training.data.frame_stride},
        {"context_range", opt.training.data.context_range},
        {"gating_radius", opt.system.gating_radius},
        {"svm_c", opt.training.similarity.c},
        {"svm_loss", anchoring::to_string(opt.training.similarity.loss)},
        {"unary_mode", flags->objective.unary_mode},
        {"crf_graphs", anchoring::to_string(opt.training.graphs)},
        {"l2_node",
         flags->objective.l2_node == "auto" ? nlohmann::json("auto") : nlohmann::json(opt.training.objective.l2_node)},
        {"l2_edge",
         flags->objective.l2_edge == "auto" ? nlohmann::json("auto") : nlohmann::json(opt.training.objective.l2_edge)},
        {"inner_folds", flags->objective.inner_folds},
        {"select_rule", flags->objective.select_rule},
        {"select_score", flags->objective.select_score},
        {"select_default", {flags->objective.select_default.l2_node, flags->objective.select_default.l2_edge}},
        {"crf_sharing", flags->objective.crf_sharing},
        {"selection_max_graphs", flags->objective.selection_max_graphs},
        {"max_evaluations", opt.training.trainer.max_evaluations},
        {"association", flags->association},
        {"threshold", opt.system.association.threshold},
        {"inference", pgm::to_string(opt.system.inference.method())},
        {"inference_options", pgm::to_params(opt.system.inference)},
        {"track_category", anchoring::to_string(opt.system.track_category)},
        {"min_points", opt.system.removed_object.min_points},
        {"min_fraction", opt.system.removed_object.min_fraction},
        {"inside_margin", opt.system.removed_object.inside_margin},
        {"removal_confirmations", opt.system.removal_confirmations}};
    std::string command = "anchoring evaluate " + flags->dataset + " --out " + flags->out;
    for (const auto* opt_ptr : cmd->get_options()) {
      const std::string name = opt_ptr->get_name();
      if (opt_ptr->count() == 0 || name == "dataset" || name == "--out" || name == "--help" || name == "--json" ||
          name == "--quiet")
        continue;
      command += " " + name + " " + opt_ptr->as<std::string>();
    }
    anchoring::write_confusion_png(r.categories, r.confusion, anchoring::confusion_figure_title(r),
                                   out / "confusion.png");
    anchoring::write_similarity_png(r.similarity_samples, r.similarity_all, out / "similarity.png");
    anchoring::write_evaluation_outputs(out, r, command, options);
    if (!flags->json.empty()) {
      json_output::write(flags->json, json_output::document("anchoring-evaluation", 1,
                                                            anchoring::evaluation_results_json(r, command, options)));
    }
    if (flags->json == "-") return;
    const auto& a = r.accuracy.at("CRF+A+Loc").total;
    std::printf("scenes: %zu, tracks: %d, CRF+A+Loc %.2f %%, Loc %.2f %%, association %.2f %%, %.1f s\n",
                r.scenes.size(), a.total, 100 * a.accuracy(), 100 * r.accuracy.at("Loc").total.accuracy(),
                100 * r.association.accuracy, elapsed());
    std::printf("written: %s/results.json, %s/report.md, %s/confusion.png, %s/similarity.png\n", flags->out.c_str(),
                flags->out.c_str(), flags->out.c_str(), flags->out.c_str());
  });
}

}  // namespace anchoring_app
