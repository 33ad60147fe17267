#include "method_table.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "crf_options.hpp"
#include "method_help.hpp"
#include "pgm/crf_pipeline.hpp"
#include "pgm/output_file.hpp"

namespace pgm_app {

void add_method_flags(CLI::App& cmd, MethodFlags& flags, const std::string& json_help) {
  CLI::Option* methods =
      cmd.add_option("--methods", flags.methods, "Comma-separated MAP inference methods (default: icm)");
  cmd.add_option("--method,-m", flags.method, "One MAP inference method (the same as --methods NAME)")
      ->excludes(methods);
  cmd.add_option("--param", flags.params,
                 "Method option KEY=VALUE (every method) or METHOD:KEY=VALUE (one method); repeatable; the options "
                 "of each method are listed below");
  cmd.footer(method_help::options_footer("MAP methods (--methods) and their options (--param KEY=VALUE):",
                                         [](const pgm::MethodCapabilities& c) { return c.map; }));
  cmd.add_option("--json", flags.json, json_help);
}

namespace {

// A JSON number, or null when there is nothing to score.
nlohmann::ordered_json score_or_null(double x, int total) {
  return total > 0 ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json per_class_entry(const pgm::ClassificationReport& r, std::size_t c) {
  nlohmann::ordered_json e;
  e["precision"] = r.precision[c];
  e["recall"] = r.recall[c];
  e["f1"] = r.f1[c];
  e["support"] = r.support[c];
  return e;
}

}  // namespace

std::vector<pgm::Method> parse_method_list(const std::string& list) { return pgm::parse_crf_method_list(list); }

pgm::MethodParams method_params_for(pgm::Method m, std::span<const pgm::Method> methods,
                                    std::span<const std::string> specs) {
  return pgm::crf_method_params(m, methods, specs);
}

std::vector<pgm::NamedMapSolver> make_map_solvers(std::span<const pgm::Method> methods,
                                                  std::span<const std::string> param_specs) {
  return pgm::make_crf_map_solvers(methods, param_specs);
}

void print_method_table(std::ostream& out, std::span<const pgm::MethodScores> scores) {
  const std::vector<std::string> head = {"method", "accuracy", "macro F1", "mean energy", "time/graph [us]"};
  std::vector<std::vector<std::string>> rows;
  char buf[64];
  for (const pgm::MethodScores& s : scores) {
    std::vector<std::string> row{s.method};
    if (s.total > 0) {
      std::snprintf(buf, sizeof buf, "%.4f", s.accuracy);
      row.emplace_back(buf);
      std::snprintf(buf, sizeof buf, "%.4f", s.macro_f1);
      row.emplace_back(buf);
    } else {
      row.emplace_back("-");
      row.emplace_back("-");
    }
    std::snprintf(buf, sizeof buf, "%.6f", s.mean_energy);
    row.emplace_back(buf);
    std::snprintf(buf, sizeof buf, "%.1f", s.seconds_per_graph * 1e6);
    row.emplace_back(buf);
    rows.push_back(std::move(row));
  }
  std::vector<std::size_t> width(head.size());
  for (std::size_t c = 0; c < head.size(); ++c) {
    width[c] = head[c].size();
    for (const auto& r : rows) width[c] = std::max(width[c], r[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      s += c == 0 ? cells[c] + pad : pad + cells[c];  // names left-aligned, numbers right-aligned
      if (c + 1 < cells.size()) s += "  ";
    }
    out << s << '\n';
  };
  line(head);
  for (const auto& r : rows) line(r);
}

void print_method_reports(std::ostream& out, std::span<const pgm::MethodScores> scores) {
  for (const pgm::MethodScores& s : scores) {
    out << "method " << s.method << '\n';
    for (std::size_t t = 0; t < s.reports.size(); ++t)
      if (s.reports[t].total > 0) print_report(out, s.node_types[t], s.reports[t]);
  }
}

nlohmann::ordered_json method_scores_json(const pgm::MethodScores& s) {
  nlohmann::ordered_json j;
  j["method"] = s.method;
  j["graphs"] = s.graphs;
  j["nodes_scored"] = s.total;
  j["correct"] = s.correct;
  j["accuracy"] = score_or_null(s.accuracy, s.total);
  j["macro_f1"] = score_or_null(s.macro_f1, s.total);
  const bool qualify = s.reports.size() > 1;
  nlohmann::ordered_json per_class = nlohmann::ordered_json::object();
  nlohmann::ordered_json types = nlohmann::ordered_json::array();
  for (std::size_t t = 0; t < s.reports.size(); ++t) {
    const pgm::ClassificationReport& r = s.reports[t];
    nlohmann::ordered_json type_classes = nlohmann::ordered_json::object();
    for (std::size_t c = 0; c < r.classes.size(); ++c) {
      per_class[qualify ? s.node_types[t] + "/" + r.classes[c] : r.classes[c]] = per_class_entry(r, c);
      type_classes[r.classes[c]] = per_class_entry(r, c);
    }
    nlohmann::ordered_json confusion = nlohmann::ordered_json::array();
    for (Eigen::Index a = 0; a < r.confusion.rows(); ++a) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (Eigen::Index b = 0; b < r.confusion.cols(); ++b) row.push_back(r.confusion(a, b));
      confusion.push_back(std::move(row));
    }
    nlohmann::ordered_json type;
    type["node_type"] = s.node_types[t];
    type["nodes_scored"] = r.total;
    type["correct"] = r.correct;
    type["accuracy"] = score_or_null(r.accuracy, r.total);
    type["macro_f1"] = score_or_null(r.macro_f1, r.total);
    type["per_class"] = std::move(type_classes);
    type["confusion"] = std::move(confusion);
    types.push_back(std::move(type));
  }
  j["per_class"] = std::move(per_class);
  j["node_types"] = std::move(types);
  j["mean_energy"] = s.mean_energy;
  j["seconds_per_graph"] = s.seconds_per_graph;
  return j;
}

nlohmann::ordered_json method_scores_json(std::span<const pgm::MethodScores> scores) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const pgm::MethodScores& s : scores) a.push_back(method_scores_json(s));
  return a;
}

void write_json(const std::string& path, const nlohmann::ordered_json& doc) {
  pgm::OutputFile out(path);
  // Class and group names come from files: replace invalid UTF-8 rather than fail after the work is done.
  out.stream() << doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << '\n';
  out.commit();
}

}  // namespace pgm_app
