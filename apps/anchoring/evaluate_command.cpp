// anchoring evaluate DATASET_DIR --out DIR: the experiments of Section 5
// (leave-one-scene-out cross-validation, anchoring/evaluation.hpp); writes
// DIR/results.json (every figure by stable keys), DIR/report.md (the tables,
// the figures, the command and the options), DIR/confusion.png (Fig. 12),
// DIR/similarity.png (Fig. 11) and DIR/events/<scene>.jsonl.
#include <cairo.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "pgm/output_file.hpp"
#include "anchoring/evaluation.hpp"
#include "anchoring/png_file.hpp"
#include "anchoring/recording_reader.hpp"
#include "cli_main.hpp"
#include "commands.hpp"
#include "json_output.hpp"

namespace anchoring_app {
namespace {

// Fig. 12: row-normalised confusion matrix, counts in the cells.
void write_confusion_png(const anchoring::EvaluationResults& r, const std::filesystem::path& path) {
  const int k = static_cast<int>(r.categories.size());
  const int cell = 56, left = 110, top = 60;
  const int w = left + k * cell + 20, h = top + k * cell + 80;
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  cairo_t* cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 13);
  const auto& acc = r.accuracy.at("CRF+A+Loc").total;
  char title[128];
  std::snprintf(title, sizeof title, "CRF+A+Loc per track: accuracy %.2f %% (%d tracks)", 100 * acc.accuracy(), acc.total);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, 10, 22);
  cairo_show_text(cr, title);
  cairo_set_font_size(cr, 11);
  for (int i = 0; i < k; ++i) {
    int row = 0;
    for (int j = 0; j < k; ++j) row += r.confusion[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    for (int j = 0; j < k; ++j) {
      const int c = r.confusion[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      const double f = row > 0 ? static_cast<double>(c) / row : 0.0;
      cairo_rectangle(cr, left + j * cell, top + i * cell, cell, cell);
      cairo_set_source_rgb(cr, 1 - 0.8 * f, 1 - 0.6 * f, 1);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
      cairo_set_line_width(cr, 1);
      cairo_stroke(cr);
      char text[32];
      std::snprintf(text, sizeof text, "%d", c);
      cairo_set_source_rgb(cr, f > 0.6 ? 1 : 0, f > 0.6 ? 1 : 0, f > 0.6 ? 1 : 0);
      cairo_move_to(cr, left + j * cell + cell / 2 - 8, top + i * cell + cell / 2 + 4);
      cairo_show_text(cr, text);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, 8, top + i * cell + cell / 2 + 4);
    cairo_show_text(cr, r.categories[static_cast<std::size_t>(i)].c_str());
    cairo_save(cr);
    cairo_translate(cr, left + i * cell + cell / 2 + 4, top + k * cell + 75);
    cairo_rotate(cr, -M_PI / 2);
    cairo_move_to(cr, 0, 0);
    cairo_show_text(cr, r.categories[static_cast<std::size_t>(i)].c_str());
    cairo_restore(cr);
  }
  cairo_move_to(cr, 8, top - 8);
  cairo_show_text(cr, "truth \\ predicted");
  anchoring::write_png_atomically(s, cr, path);
}

// Fig. 11: distance vs. type difference of the set (a) pairs, with the
// boundary of the SVM trained on all of them.
void write_similarity_png(const anchoring::EvaluationResults& r, const std::filesystem::path& path) {
  const int w = 640, h = 480, left = 60, bottom = 50, right = 20, top = 40;
  double xmax = 0.0, ymax = 0.0;
  for (const auto& p : r.similarity_samples) {
    xmax = std::max(xmax, p[0]);
    ymax = std::max(ymax, p[1]);
  }
  xmax = xmax > 0 ? xmax * 1.05 : 1.0;
  ymax = ymax > 0 ? ymax * 1.05 : 1.0;
  auto X = [&](double x) { return left + x / xmax * (w - left - right); };
  auto Y = [&](double y) { return h - bottom - y / ymax * (h - top - bottom); };
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  cairo_t* cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  for (int pass = 0; pass < 2; ++pass) {  // different first, same on top
    for (const auto& p : r.similarity_samples) {
      const bool same = p[2] > 0.5;
      if (same != (pass == 1)) continue;
      cairo_arc(cr, X(p[0]), Y(p[1]), 2.5, 0, 2 * M_PI);
      if (same) cairo_set_source_rgba(cr, 0.1, 0.6, 0.1, 0.8);
      else cairo_set_source_rgba(cr, 0.85, 0.2, 0.2, 0.5);
      cairo_fill(cr);
    }
  }
  // Boundary: n0 (x - m0)/s0 + n1 (y - m1)/s1 + b = 0.
  const auto& m = r.similarity_all;
  if (m.trained() && m.num_features() == 2) {
    const double n0 = m.normal()[0] / m.scale()[0], n1 = m.normal()[1] / m.scale()[1];
    const double c = m.offset() - n0 * m.mean()[0] - n1 * m.mean()[1];
    cairo_save(cr);
    cairo_rectangle(cr, left, top, w - left - right, h - top - bottom);
    cairo_clip(cr);
    cairo_set_source_rgb(cr, 0, 0, 0.8);
    cairo_set_line_width(cr, 2);
    if (std::abs(n1) > 1e-12) {
      cairo_move_to(cr, X(0), Y(-c / n1));
      cairo_line_to(cr, X(xmax), Y(-(c + n0 * xmax) / n1));
    } else if (std::abs(n0) > 1e-12) {
      cairo_move_to(cr, X(-c / n0), Y(0));
      cairo_line_to(cr, X(-c / n0), Y(ymax));
    }
    cairo_stroke(cr);
    cairo_restore(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, left, top, w - left - right, h - top - bottom);
  cairo_stroke(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  char text[128];
  std::snprintf(text, sizeof text, "distance (m), 0 .. %.2f", xmax);
  cairo_move_to(cr, w / 2 - 60, h - 15);
  cairo_show_text(cr, text);
  cairo_save(cr);
  std::snprintf(text, sizeof text, "diff_object_types_norm, 0 .. %.2f", ymax);
  cairo_translate(cr, 20, h / 2 + 90);
  cairo_rotate(cr, -M_PI / 2);
  cairo_move_to(cr, 0, 0);
  cairo_show_text(cr, text);
  cairo_restore(cr);
  cairo_move_to(cr, left, 25);
  cairo_show_text(cr, "green: same object, red: different object, blue: SVM boundary (set a)");
  anchoring::write_png_atomically(s, cr, path);
}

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

std::string report_markdown(const anchoring::EvaluationResults& r, const std::string& command,
                            const nlohmann::json& options) {
  std::ostringstream o;
  o << "# Anchoring evaluation (leave-one-scene-out, Section 5)\n\n";
  o << "Command:\n\n```sh\n" << command << "\n```\n\n";
  o << "Scenes (" << r.scenes.size() << "):";
  for (const auto& s : r.scenes) o << ' ' << s;
  o << "\n\nOptions:\n\n```json\n" << options.dump(2) << "\n```\n\n";
  auto binary = [&](const anchoring::BinaryReport& b) {
    o << "| | precision | recall | F1 | support |\n|---|---|---|---|---|\n";
    o << "| different object | " << num(b.different.precision) << " | " << num(b.different.recall) << " | "
      << num(b.different.f1) << " | " << b.different.support << " |\n";
    o << "| same object | " << num(b.same.precision) << " | " << num(b.same.recall) << " | " << num(b.same.f1) << " | "
      << b.same.support << " |\n";
    o << "| avg / total | " << num(b.average.precision) << " | " << num(b.average.recall) << " | "
      << num(b.average.f1) << " | " << b.average.support << " |\n\n";
  };
  o << "## Table 4: similarity SVM on the transformed dataset\n\n";
  for (const auto& [name, rep] : r.similarity) {
    o << "### (" << name << ")\n\n";
    binary(rep);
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
  binary(r.association);
  o << "## Table 7: per-track accuracy (majority vote)\n\n";
  o << "| | Loc | CRF+A | CRF+Loc | CRF+A+Loc |\n|---|---|---|---|---|\n";
  for (const char* part : {"small", "others", "total"}) {
    o << "| " << (std::string(part) == "small" ? "small objects (fork, knife, spoon)" : part) << " |";
    for (const auto& m : anchoring::kTable7Methods) {
      const auto& a = r.accuracy.at(m);
      const auto& c = std::string(part) == "small" ? a.small : std::string(part) == "others" ? a.others : a.total;
      o << ' ' << pct(c.accuracy()) << " (" << c.correct << "/" << c.total << ") |";
    }
    o << '\n';
  }
  o << "\n## Fig. 12: confusion matrix of CRF+A+Loc (per track)\n\n![confusion matrix](confusion.png)\n\n";
  o << "## Fig. 11: similarity pairs of feature set (a) with the SVM boundary\n\n![similarity](similarity.png)\n\n";
  o << "## Removed-object detection (Algorithm 2) against the truth lines\n\n";
  o << "Destroy events: " << r.removal.destroyed << ", of removed objects: " << r.removal.destroyed_removed
    << ", of artifacts: " << r.removal.destroyed_artifact << ", of objects still present: "
    << r.removal.destroyed_present() << " (" << r.removal.destroyed_present_reanchored
    << " of them anchored again later; precision " << num(r.removal.precision())
    << "); removed objects with an anchor: " << r.removal.removed
    << ", detected: " << r.removal.removed_detected << " (recall " << num(r.removal.recall()) << ").\n\n";
  const auto& t = r.timings;
  double train = 0;
  for (double s : t.training_seconds) train += s;
  o << "## Timings\n\n";
  o << "| | value |\n|---|---|\n";
  o << "| training per fold (mean of " << t.training_seconds.size() << ") | "
    << num(t.training_seconds.empty() ? 0.0 : train / t.training_seconds.size()) << " s |\n";
  char b[64];
  std::snprintf(b, sizeof b, "%.3f ms", 1e3 * t.feature_extraction_seconds);
  o << "| feature extraction per scene graph (" << t.scene_graphs << " graphs) | " << b << " |\n";
  std::snprintf(b, sizeof b, "%.3f ms", 1e3 * t.inference_seconds);
  o << "| MAP inference per scene graph | " << b << " |\n";
  std::snprintf(b, sizeof b, "%.3f ms", 1e3 * t.frame_pipeline_seconds);
  o << "| frame pipeline per frame (" << t.frames << " frames) | " << b << " |\n";
  o << "| whole evaluation | " << num(t.total_seconds) << " s |\n\n";
  o << "## Per scene\n\n| scene | frames | tracks | CRF+A+Loc | Loc |\n|---|---|---|---|---|\n";
  for (const auto& f : r.folds) {
    o << "| " << f.scene << " | " << f.frames << " | " << f.tracks << " | " << pct(f.full_system.accuracy()) << " | "
      << pct(f.local.accuracy()) << " |\n";
  }
  return o.str();
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("evaluate", "Leave-one-scene-out evaluation of Section 5 (Tables 4-7, Figs. 11-12)");
  struct Flags {
    std::string dataset, out;
    std::string feature_set = "a";
    std::string association = "hungarian";
    std::string inference = "icm";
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
  cmd->add_option("--method,--inference", flags->inference, "MAP method of the CRF (--inference is an older name)")
      ->capture_default_str();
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
    opt.system.inference = pgm::parse_method(flags->inference);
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
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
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
    nlohmann::json options = {{"feature_set", flags->feature_set},
                              {"max_scenes", opt.max_scenes},
                              {"frame_stride", opt.training.data.frame_stride},
                              {"context_range", opt.training.data.context_range},
                              {"gating_radius", opt.system.gating_radius},
                              {"svm_c", opt.training.similarity.c},
                              {"svm_loss", anchoring::to_string(opt.training.similarity.loss)},
                              {"unary_mode", pgm::to_string(opt.training.unary_mode)},
                              {"crf_graphs", anchoring::to_string(opt.training.graphs)},
                              {"l2_node", flags->objective.l2_node == "auto" ? nlohmann::json("auto")
                                                                             : nlohmann::json(opt.training.objective.l2_node)},
                              {"l2_edge", flags->objective.l2_edge == "auto" ? nlohmann::json("auto")
                                                                             : nlohmann::json(opt.training.objective.l2_edge)},
                              {"inner_folds", flags->objective.inner_folds},
                              {"crf_sharing", flags->objective.crf_sharing},
                              {"selection_max_graphs", flags->objective.selection_max_graphs},
                              {"max_evaluations", opt.training.trainer.max_evaluations},
                              {"association", flags->association},
                              {"threshold", opt.system.association.threshold},
                              {"inference", flags->inference},
                              {"track_category", anchoring::to_string(opt.system.track_category)},
                              {"min_points", opt.system.removed_object.min_points},
                              {"min_fraction", opt.system.removed_object.min_fraction},
                              {"inside_margin", opt.system.removed_object.inside_margin},
                              {"removal_confirmations", opt.system.removal_confirmations}};
    nlohmann::json j = anchoring::to_json(r);
    j["options"] = options;
    write_confusion_png(r, out / "confusion.png");
    write_similarity_png(r, out / "similarity.png");
    std::string command = "anchoring evaluate " + flags->dataset + " --out " + flags->out;
    for (const auto* opt_ptr : cmd->get_options()) {
      const std::string name = opt_ptr->get_name();
      if (opt_ptr->count() == 0 || name == "dataset" || name == "--out" || name == "--help" || name == "--json" ||
          name == "--quiet")
        continue;
      command += " " + name + " " + opt_ptr->as<std::string>();
    }
    j["command"] = command;
    pgm::write_output_file(out / "results.json", [&](std::ostream& o) { o << j.dump(1) << "\n"; });
    pgm::write_output_file(out / "report.md", [&](std::ostream& o) { o << report_markdown(r, command, options); });
    if (!flags->json.empty()) json_output::write(flags->json, json_output::document("anchoring-evaluation", 1, j));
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
