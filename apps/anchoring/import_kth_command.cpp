// anchoring import-kth DIR --out DATASET [--context-range R]: turns a
// directory of annotated KTH desk scenes (KTH-3D-TOTAL XML) into a labelled
// CRF dataset for `pgm train / evaluate / crossval` (one graph per scene,
// group = desk). See docs/features/kth-desk-scenes.md.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "anchoring/scene_features.hpp"
#include "commands.hpp"
#include "features/kth_scene.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/output_file.hpp"

namespace anchoring_app {

void add_import_kth_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("import-kth", "Import annotated KTH desk scenes as a labelled CRF dataset");
  struct Flags {
    std::string dir;
    std::string out;
    double context_range = anchoring::SceneFeatureOptions{}.context_range;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  cmd->add_option("DIR", flags->dir, "Directory of scenario .xml files")->required();
  cmd->add_option("--out,-o", flags->out, "Dataset file to write")->required();
  cmd->add_flag("--quiet,-q", flags->quiet, "No summary on stderr");
  cmd->add_option("--context-range", flags->context_range, "Largest horizontal centroid distance of an edge, metres")
      ->capture_default_str();
  cmd->callback([flags] {
    anchoring::SceneFeatureOptions options;
    options.context_range = flags->context_range;
    options.validate();
    std::vector<std::filesystem::path> inputs{flags->dir};
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(flags->dir, ec)) inputs.push_back(e.path());
    pgm::ensure_not_an_input(flags->out, inputs);
    const auto scenes = features::read_kth_directory(flags->dir);
    const pgm::CrfDataset ds = anchoring::kth_dataset(scenes, options);
    pgm::write_crf_dataset(flags->out, ds);
    std::size_t nodes = 0;
    std::size_t edges = 0;
    for (const auto& g : ds.graphs) {
      nodes += g.graph.nodes.size();
      edges += g.graph.edges.size();
    }
    if (!flags->quiet)
      std::cerr << "import-kth: " << ds.graphs.size() << " scenes, " << nodes << " objects, " << edges << " edges, "
                << ds.schema.node_types[0].classes.size() << " classes -> " << flags->out << '\n';
  });
}

}  // namespace anchoring_app
