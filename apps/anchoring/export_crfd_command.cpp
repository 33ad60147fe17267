// anchoring export-crfd RECORDINGS... --out DATASET: the labelled scene
// graphs of recordings as a pgm CRF dataset (docs/pgm/training.md, "Dataset
// file format"), so that `pgm train`, `pgm crossval` and `pgm evaluate` run
// on anchoring data. Without --model the graphs are those of the
// perfect-association run `anchoring train` learns from (Section 5.3.1);
// with --model they are the scene graphs the pipeline itself builds with the
// model's similarity SVM (ghosts and all, as `--crf-graphs pipeline`). Each
// graph's group is its recording's scene, so leave-one-group-out
// cross-validation leaves out whole scenes.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "anchoring/anchoring_model.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/scene_features.hpp"
#include "anchoring/training.hpp"
#include "commands.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/output_file.hpp"

namespace anchoring_app {

void add_export_crfd_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export-crfd", "Write the labelled scene graphs of recordings as a pgm CRF dataset (for pgm train / crossval)");
  struct Flags {
    std::vector<std::string> recordings;
    std::string out;
    std::string model;
    anchoring::TrainingDataOptions data;
    double gating_radius = anchoring::AnchoringOptions{}.gating_radius;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  cmd->add_option("recordings", flags->recordings, "Recording directories (with ground truth)")->required();
  cmd->add_option("--out,-o", flags->out, "Dataset file to write (pgm-crf-dataset)")->required();
  cmd->add_option("--model", flags->model,
                  "Model of `anchoring train`: export the scene graphs the pipeline builds with its similarity SVM "
                  "(default: those of the perfect-association run)");
  cmd->add_option("--context-range", flags->data.context_range,
                  "Context range of the scene graphs (m); with --model, default: the model's")
      ->capture_default_str();
  cmd->add_option("--frame-stride", flags->data.frame_stride, "Every N-th frame gives a scene graph")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--gating-radius", flags->gating_radius,
                  "Gating radius of the association (m); with --model, default: the model's")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", flags->quiet, "No summary on stderr");
  cmd->callback([flags, cmd] {
    std::vector<std::filesystem::path> inputs;
    for (const auto& r : flags->recordings) inputs.push_back(anchoring::recording_file(r));
    if (!flags->model.empty()) inputs.emplace_back(flags->model);
    pgm::ensure_not_an_input(flags->out, inputs);
    anchoring::TrainingDataOptions options = flags->data;
    std::vector<std::string> categories;
    std::vector<pgm::LabelledCrfGraph> graphs;
    if (flags->model.empty()) {
      options.gating_radius = flags->gating_radius;
      options.validate();
      anchoring::TrainingData data;
      for (const auto& r : flags->recordings) {
        anchoring::RecordingReader reader(r, {.check_clouds = false});
        anchoring::collect_training_data(reader, options, data);
      }
      categories = data.categories;
      graphs = std::move(data.graphs);
    } else {
      const anchoring::AnchoringModel model = anchoring::read_anchoring_model(flags->model);
      if (cmd->get_option("--context-range")->count() == 0) options.context_range = model.context_range;
      anchoring::AnchoringOptions system;
      system.gating_radius =
          cmd->get_option("--gating-radius")->count() == 0 ? model.gating_radius : flags->gating_radius;
      system.context_range = options.context_range;
      options.gating_radius = system.gating_radius;
      options.validate();
      for (const auto& r : flags->recordings) {
        anchoring::RecordingReader reader(r, {.check_clouds = false});
        if (reader.header().categories != model.categories) {
          throw std::runtime_error(reader.file().string() + ":1: categories differ from those of the model " +
                                   flags->model);
        }
        anchoring::collect_pipeline_graphs(reader, model, system, options, graphs);
      }
      categories = model.categories;
    }
    if (graphs.empty()) throw std::runtime_error("export-crfd: the recordings gave no scene graph with a true object");
    pgm::CrfDataset ds;
    ds.schema = anchoring::scene_schema(categories);
    ds.graphs = std::move(graphs);
    pgm::write_crf_dataset(flags->out, ds);
    if (!flags->quiet) {
      std::size_t nodes = 0, edges = 0;
      std::set<std::string> groups;
      for (const auto& g : ds.graphs) {
        nodes += g.graph.nodes.size();
        edges += g.graph.edges.size();
        groups.insert(g.group);
      }
      std::cerr << "export-crfd: " << ds.graphs.size() << " scene graphs (" << nodes << " nodes, " << edges
                << " edges) of " << groups.size() << (groups.size() == 1 ? " scene" : " scenes") << ", "
                << categories.size() << " classes -> " << flags->out << '\n';
    }
  });
}

}  // namespace anchoring_app
