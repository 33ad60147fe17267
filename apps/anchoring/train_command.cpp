// anchoring train RECORDINGS... --out MODEL: trains the CRF of joint object
// recognition on scene graphs built from the recordings and the similarity
// SVM on pairs from a perfect-association run (Section 5.3.1); writes one
// model file (docs/anchoring/pipeline.md).
#include <cstdio>
#include <iostream>
#include <memory>

#include "anchoring/anchoring_model.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/training.hpp"
#include "cli_main.hpp"
#include "commands.hpp"
#include "pgm/output_file.hpp"
#include "pgm/run_monitor.hpp"

namespace anchoring_app {

void add_train_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train the CRF and the similarity SVM from recordings with ground truth");
  struct Flags {
    std::vector<std::string> recordings;
    std::string out;
    std::string feature_set = "a";
    CrfObjectiveFlags objective;
    anchoring::AnchoringTrainingOptions options;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  auto& o = flags->options;
  cmd->add_option("recordings", flags->recordings, "Recording directories (with ground truth)")->required();
  cmd->add_option("--out,-o", flags->out, "Model file to write")->required();
  cmd->add_flag("--quiet,-q", flags->quiet, "No progress lines on stderr");
  cmd->add_option("--feature-set", flags->feature_set, "Similarity features, Section 5.3.1: a, b, c, d or all")
      ->capture_default_str()
      ->check(cli_main::accepted_by(features::parse_similarity_feature_set, "a|b|c|d|all"));
  cmd->add_option("--gating-radius", o.data.gating_radius, "Gating radius for the similarity pairs (m)")
      ->capture_default_str();
  cmd->add_option("--context-range", o.data.context_range, "Context range of the training scene graphs (m)")
      ->capture_default_str();
  cmd->add_option("--frame-stride", o.data.frame_stride, "Use every N-th frame as a CRF training graph")
      ->capture_default_str();
  cmd->add_option("--svm-c", o.similarity.c, "SVM cost parameter C")->capture_default_str();
  cmd->add_flag("--balance-classes", o.similarity.balance_classes, "Weight SVM classes by inverse frequency");
  add_crf_objective_flags(*cmd, flags->objective);
  cmd->add_option("--max-evaluations", o.trainer.max_evaluations, "Objective evaluations of the CRF optimiser")
      ->capture_default_str();
  cmd->add_option("--threads", o.objective.num_threads, "Worker threads for the objective (0 = all cores)")
      ->capture_default_str();
  cmd->callback([flags] {
    auto& opt = flags->options;
    opt.data.feature_set = features::parse_similarity_feature_set(flags->feature_set);
    apply_crf_objective_flags(flags->objective, opt);
    const pgm::Stopwatch watch;
    auto elapsed = [&] { return watch.seconds(); };
    std::vector<std::filesystem::path> inputs;
    for (const auto& r : flags->recordings) inputs.push_back(anchoring::recording_file(r));
    pgm::ensure_not_an_input(flags->out, inputs);
    anchoring::TrainingData data;
    for (std::size_t i = 0; i < flags->recordings.size(); ++i) {
      anchoring::RecordingReader reader(flags->recordings[i], {.check_clouds = false});
      anchoring::collect_training_data(reader, opt.data, data);
      if (!flags->quiet)
        std::fprintf(stderr, "train: read %zu/%zu %s (%zu pairs, %zu graphs so far) %.1f s\n", i + 1,
                     flags->recordings.size(), flags->recordings[i].c_str(), data.similarity.size(), data.graphs.size(),
                     elapsed());
    }
    opt.trainer.callback = [&](const pgm::TrainingProgress& p) {
      if (!flags->quiet && p.evaluation % 25 == 0) {
        std::fprintf(stderr, "train: CRF evaluation %d, objective %.6g, |grad| %.3g, %.1f s\n", p.evaluation,
                     p.objective, p.gradient_norm, elapsed());
      }
      return true;
    };
    if (opt.graphs != anchoring::CrfTrainingGraphs::kPerfect) {
      // The CRF learns from the scene graphs the pipeline itself builds with
      // the similarity SVM trained here.
      const anchoring::SimilarityModel svm = anchoring::train_similarity_model(data, opt);
      anchoring::AnchoringOptions system;
      system.gating_radius = opt.data.gating_radius;
      const std::vector<std::filesystem::path> recordings(flags->recordings.begin(), flags->recordings.end());
      data.graphs = anchoring::crf_training_graphs(data, svm, recordings, opt, system);
      if (!flags->quiet)
        std::fprintf(stderr, "train: %zu scene graphs from the pipeline's own runs (%s) %.1f s\n", data.graphs.size(),
                     anchoring::to_string(opt.graphs).c_str(), elapsed());
    }
    const anchoring::AnchoringModel model = anchoring::train_anchoring_model(data, opt);
    anchoring::write_anchoring_model(flags->out, model);
    const anchoring::SimilarityReport rep = model.similarity.evaluate(data.similarity);
    std::printf("recordings: %d, frames: %ld\n", data.recordings, data.frames);
    std::printf("CRF: %zu scene graphs, %d weights, objective %.6g -> %.6g (%s, %d evaluations)\n", data.graphs.size(),
                model.crf.num_parameters(), model.crf_training->initial_objective, model.crf_training->final_objective,
                model.crf_training->termination.c_str(), model.crf_training->evaluations);
    print_crf_selection(model.crf_training->selection, model.crf_training->l2_node, model.crf_training->l2_edge);
    std::printf(
        "similarity SVM (%s): %d same / %d different pairs; on the training pairs: accuracy %.4f, "
        "same-object precision %.4f recall %.4f F1 %.4f\n",
        features::to_string(model.similarity.feature_set()).c_str(), rep.same_total, rep.different_total,
        rep.accuracy(), rep.precision_same(), rep.recall_same(), rep.f1_same());
    std::printf("written: %s in %.1f s\n", flags->out.c_str(), elapsed());
  });
}

}  // namespace anchoring_app
