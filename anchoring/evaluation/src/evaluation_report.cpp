#include "anchoring/evaluation_report.hpp"

#include <cstdio>
#include <ostream>
#include <sstream>

#include "pgm/output_file.hpp"

namespace anchoring {
namespace {

std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f %%", 100 * x);
  return b;
}

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", x);
  return b;
}

std::string ms(double seconds) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3f ms", 1e3 * seconds);
  return b;
}

void binary_table(std::ostream& o, const BinaryReport& b) {
  o << "| | precision | recall | F1 | support |\n|---|---|---|---|---|\n";
  o << "| different object | " << num(b.different.precision) << " | " << num(b.different.recall) << " | "
    << num(b.different.f1) << " | " << b.different.support << " |\n";
  o << "| same object | " << num(b.same.precision) << " | " << num(b.same.recall) << " | " << num(b.same.f1) << " | "
    << b.same.support << " |\n";
  o << "| avg / total | " << num(b.average.precision) << " | " << num(b.average.recall) << " | " << num(b.average.f1)
    << " | " << b.average.support << " |\n\n";
}

}  // namespace

nlohmann::json evaluation_results_json(const EvaluationResults& r, const std::string& command,
                                       const nlohmann::json& options) {
  nlohmann::json j = to_json(r);
  j["options"] = options;
  j["command"] = command;
  return j;
}

std::string evaluation_report_markdown(const EvaluationResults& r, const std::string& command,
                                       const nlohmann::json& options) {
  std::ostringstream o;
  o << "# Anchoring evaluation (leave-one-scene-out, Section 5)\n\n";
  o << "Command:\n\n```sh\n" << command << "\n```\n\n";
  o << "Scenes (" << r.scenes.size() << "):";
  for (const auto& s : r.scenes) o << ' ' << s;
  o << "\n\nOptions:\n\n```json\n" << options.dump(2) << "\n```\n\n";
  o << "## Table 4: similarity SVM on the transformed dataset\n\n";
  for (const auto& [name, rep] : r.similarity) {
    o << "### (" << name << ")\n\n";
    binary_table(o, rep);
  }
  const auto& d = r.decisions;
  o << "## Table 5: data-association decisions (feature set of the system's SVM)\n\n";
  o << "| | created new anchor | associated to existing anchor | total |\n|---|---|---|---|\n";
  o << "| different object | " << d.different_created << " | " << d.different_associated << " | "
    << d.different_created + d.different_associated << " |\n";
  o << "| same object | " << d.same_created << " | " << d.same_associated << " | " << d.same_created + d.same_associated
    << " |\n\n";
  o << "Correct decisions: " << d.different_created + d.same_associated << " of " << d.total() << " ("
    << pct(d.total() ? static_cast<double>(d.different_created + d.same_associated) / d.total() : 0.0) << ").\n\n";
  o << "## Table 6: classification report of the data association\n\n";
  binary_table(o, r.association);
  o << "## Table 7: per-track accuracy (majority vote)\n\n";
  o << "| | Loc | CRF+A | CRF+Loc | CRF+A+Loc |\n|---|---|---|---|---|\n";
  for (const std::string part : {"small", "others", "total"}) {
    o << "| " << (part == "small" ? "small objects (fork, knife, spoon)" : part) << " |";
    for (const auto& m : kTable7Methods) {
      const auto& a = r.accuracy.at(m);
      const auto& c = part == "small" ? a.small : part == "others" ? a.others : a.total;
      o << ' ' << pct(c.accuracy()) << " (" << c.correct << "/" << c.total << ") |";
    }
    o << '\n';
  }
  o << "\n## Fig. 12: confusion matrix of CRF+A+Loc (per track)\n\n![confusion matrix](confusion.png)\n\n";
  o << "## Fig. 11: similarity pairs of feature set (a) with the SVM boundary\n\n![similarity](similarity.png)\n\n";
  o << "## Removed-object detection (Algorithm 2) against the truth lines\n\n";
  o << "Destroy events: " << r.removal.destroyed << ", of removed objects: " << r.removal.destroyed_removed
    << ", of artifacts: " << r.removal.destroyed_artifact
    << ", of objects still present: " << r.removal.destroyed_present() << " (" << r.removal.destroyed_present_reanchored
    << " of them anchored again later; precision " << num(r.removal.precision())
    << "); removed objects with an anchor: " << r.removal.removed << ", detected: " << r.removal.removed_detected
    << " (recall " << num(r.removal.recall()) << ").\n\n";
  const auto& t = r.timings;
  double train = 0;
  for (double s : t.training_seconds) train += s;
  o << "## Timings\n\n";
  o << "| | value |\n|---|---|\n";
  o << "| training per fold (mean of " << t.training_seconds.size() << ") | "
    << num(t.training_seconds.empty() ? 0.0 : train / t.training_seconds.size()) << " s |\n";
  o << "| feature extraction per scene graph (" << t.scene_graphs << " graphs) | " << ms(t.feature_extraction_seconds)
    << " |\n";
  o << "| MAP inference per scene graph | " << ms(t.inference_seconds) << " |\n";
  o << "| frame pipeline per frame (" << t.frames << " frames) | " << ms(t.frame_pipeline_seconds) << " |\n";
  o << "| whole evaluation | " << num(t.total_seconds) << " s |\n\n";
  o << "## Per scene\n\n| scene | frames | tracks | CRF+A+Loc | Loc |\n|---|---|---|---|---|\n";
  for (const auto& f : r.folds) {
    o << "| " << f.scene << " | " << f.frames << " | " << f.tracks << " | " << pct(f.full_system.accuracy()) << " | "
      << pct(f.local.accuracy()) << " |\n";
  }
  return o.str();
}

std::string confusion_figure_title(const EvaluationResults& r) {
  const auto& acc = r.accuracy.at("CRF+A+Loc").total;
  char title[128];
  std::snprintf(title, sizeof title, "CRF+A+Loc per track: accuracy %.2f %% (%d tracks)", 100 * acc.accuracy(),
                acc.total);
  return title;
}

void write_evaluation_outputs(const std::filesystem::path& dir, const EvaluationResults& r, const std::string& command,
                              const nlohmann::json& options) {
  const nlohmann::json j = evaluation_results_json(r, command, options);
  pgm::write_output_file(dir / "results.json", [&](std::ostream& o) { o << j.dump(1) << "\n"; });
  pgm::write_output_file(dir / "report.md",
                         [&](std::ostream& o) { o << evaluation_report_markdown(r, command, options); });
}

}  // namespace anchoring
