// pgm compare MODEL: runs several inference methods on one model and prints a
// table against exact results (junction tree, where its width allows).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_main.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "method_help.hpp"
#include "pgm/inference_error.hpp"
#include "pgm/junction_tree.hpp"
#include "pgm/methods.hpp"
#include "pgm/model_file.hpp"
#include "pgm/uai_format.hpp"

namespace pgm_app {

namespace {

std::vector<pgm::Method> parse_methods(const std::string& list) {
  if (list.empty() || list == "all") return pgm::all_methods();
  std::vector<pgm::Method> out;
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (!name.empty()) out.push_back(pgm::parse_method(name));
  }
  return out;
}

std::string fixed(double x, int digits) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

std::string sci(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2e", x);
  return buf;
}

// JSON has no infinities: they are written as the strings "inf" and "-inf".
nlohmann::ordered_json json_number(const std::optional<double>& x) {
  if (!x) return nullptr;
  if (std::isinf(*x)) return *x > 0 ? "inf" : "-inf";
  return *x;
}

// A row of the JSON form, every value null until the run fills it in.
nlohmann::ordered_json json_row(const std::string& method, const std::string& task) {
  nlohmann::ordered_json j;
  j["method"] = method;
  j["task"] = task;
  j["skipped"] = nullptr;
  for (const char* key : {"energy", "gap", "lower_bound", "bound_gap", "truncated_terms", "log_z", "mean_tv", "max_tv",
                          "iterations", "converged", "seconds"}) {
    j[key] = nullptr;
  }
  return j;
}

// Why `info`'s method cannot take `graph`, from its capabilities; empty when
// it can.
std::string model_skip_reason(const pgm::MethodInfo& info, const pgm::FactorGraph& graph) {
  const pgm::MethodCapabilities& c = info.capabilities;
  if (c.pairwise_only && !graph.is_pairwise()) {
    return info.name + " takes pairwise models only; this one has a factor of " + std::to_string(graph.max_arity()) +
           " variables";
  }
  if (c.binary_only && graph.max_cardinality() > 2) {
    return info.name + " takes binary models only; this one has a variable of " +
           std::to_string(graph.max_cardinality()) + " labels";
  }
  return "";
}

// Total-variation distance between two distributions.
double tv(const Eigen::ArrayXd& p, const Eigen::ArrayXd& q) { return 0.5 * (p - q).abs().sum(); }

struct Row {
  std::string method, task, energy, gap, bound, bound_gap, truncated, log_z, mean_tv, max_tv, iterations, converged,
      seconds;
  std::string note;
};

void print_table(std::ostream& out, const std::vector<Row>& rows) {
  const std::vector<std::string> head = {"method", "task",    "energy", "gap",   "bound", "bound gap", "trunc",
                                         "log Z",  "mean TV", "max TV", "iters", "conv",  "time [s]"};
  auto cells = [](const Row& r) {
    return std::vector<std::string>{r.method, r.task,    r.energy, r.gap,        r.bound,     r.bound_gap, r.truncated,
                                    r.log_z,  r.mean_tv, r.max_tv, r.iterations, r.converged, r.seconds};
  };
  std::vector<std::size_t> width(head.size());
  for (std::size_t c = 0; c < head.size(); ++c) width[c] = head[c].size();
  for (const Row& r : rows) {
    if (!r.note.empty()) {
      // A skipped row still aligns its method and task.
      width[0] = std::max(width[0], r.method.size());
      width[1] = std::max(width[1], r.task.size());
      continue;
    }
    const auto cs = cells(r);
    for (std::size_t c = 0; c < cs.size(); ++c) width[c] = std::max(width[c], cs[c].size());
  }
  auto line = [&](const std::vector<std::string>& cs) {
    std::string s;
    for (std::size_t c = 0; c < cs.size(); ++c) {
      std::string cell = cs[c];
      const std::size_t pad = width[c] - std::min(width[c], cell.size());
      // Names left-aligned, numbers right-aligned.
      s += c < 2 ? cell + std::string(pad, ' ') : std::string(pad, ' ') + cell;
      if (c + 1 < cs.size()) s += "  ";
    }
    out << s << '\n';
  };
  line(head);
  for (const Row& r : rows) {
    if (r.note.empty()) {
      line(cells(r));
    } else {
      std::string name = r.method + std::string(width[0] - std::min(width[0], r.method.size()), ' ');
      std::string task = r.task + std::string(width[1] - std::min(width[1], r.task.size()), ' ');
      out << name << "  " << task << "  " << r.note << '\n';
    }
  }
}

}  // namespace

void add_compare_command(CLI::App& app) {
  struct Args {
    std::string model;
    std::string methods;
    std::string evidence;
    std::uint64_t exact_limit = std::uint64_t{1} << 22;
    std::string json;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  const std::string known = method_help::all_names();
  CLI::App* cmd =
      app.add_subcommand("compare", "Run several inference methods on one model and compare them with exact results");
  cmd->add_option("MODEL", args->model, "Model file (.uai or .fg)")->required();
  cmd->add_option("--methods,--method,-m", args->methods,
                  "Comma-separated methods (default: all of " + known + "); --method NAME runs one");
  cmd->add_option("--evidence,-e", args->evidence, "Evidence file (UAI .evid, variables by index)");
  cmd->add_option("--exact-limit", args->exact_limit, "Largest junction-tree clique (states) for the exact reference")
      ->capture_default_str();
  cmd->add_option("--json", args->json,
                  "Also write the comparison as JSON (format pgm-compare) to this file ('-': stdout, instead of the "
                  "table)");
  cmd->add_flag("--quiet,-q", args->quiet, "No table on stdout (with --json FILE)");
  cmd->footer(
      "Each method runs with its default options on the tasks it computes (MAP, MAR); a method whose "
      "capabilities exclude the model (pairwise-only, binary-only) gets a skipped row with the reason, and the "
      "tasks a method does not compute are listed under the table. `pgm methods` lists the capabilities.");
  cmd->callback([args]() {
    if (!args->json.empty() && args->json != "-") pgm::ensure_not_an_input(args->json, {args->model, args->evidence});
    const std::vector<pgm::Method> methods = parse_methods(args->methods);
    const pgm::LabelledGraph model = pgm::read_model(args->model);
    pgm::FactorGraph graph = model.graph;
    if (!args->evidence.empty()) {
      graph = graph.clamped(pgm::read_uai_evidence(args->evidence, model.graph));
    }
    // The table goes to stdout unless --quiet or --json - takes it.
    std::ostringstream discard;
    std::ostream& text = args->quiet || args->json == "-" ? static_cast<std::ostream&>(discard) : std::cout;
    nlohmann::ordered_json doc = json_output::document("pgm-compare", 1);
    doc["model"] = args->model;
    doc["evidence"] = args->evidence.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(args->evidence);
    doc["variables"] = graph.num_variables();
    doc["max_cardinality"] = graph.max_cardinality();
    doc["factors"] = graph.num_factors();
    doc["max_arity"] = graph.max_arity();
    doc["exact_limit"] = args->exact_limit;
    text << "model " << args->model << ": " << graph.num_variables() << " variables (max " << graph.max_cardinality()
         << " labels), " << graph.num_factors() << " factors (max arity " << graph.max_arity() << ")\n";

    std::optional<pgm::MarginalResult> exact;
    std::optional<pgm::MapResult> exact_map;
    {
      pgm::JunctionTree::Options o;
      o.max_clique_states = args->exact_limit;
      o.factor_beliefs = false;
      const pgm::JunctionTree jt(o);
      try {
        const pgm::JunctionTreeStructure s = jt.structure(graph);
        exact = jt.solve_marginals(graph);
        exact_map = jt.solve_map(graph);
        text << "exact (junction tree, min_fill): width " << s.width() << ", largest clique " << s.largest_clique_states
             << " states, log Z " << fixed(*exact->log_z, 6) << ", MAP energy " << fixed(exact_map->energy, 6)
             << "\n\n";
        doc["exact"] = {{"width", s.width()},
                        {"largest_clique_states", s.largest_clique_states},
                        {"log_z", json_number(exact->log_z)},
                        {"map_energy", json_number(exact_map->energy)}};
        doc["exact_note"] = nullptr;
      } catch (const pgm::InferenceError& e) {
        text << "exact: not feasible within --exact-limit " << args->exact_limit << " (" << e.what() << ")\n\n";
        doc["exact"] = nullptr;
        doc["exact_note"] = e.what();
      }
    }

    std::vector<Row> rows;
    nlohmann::ordered_json json_rows = nlohmann::ordered_json::array();
    std::vector<std::string> no_map, no_marginals;
    nlohmann::ordered_json not_run = nlohmann::ordered_json::array();
    for (pgm::Method m : methods) {
      const pgm::MethodInfo info = pgm::method_info(m);
      const std::string& name = info.name;
      const std::string skip = model_skip_reason(info, graph);
      const auto task_not_run = [&](const char* task, const char* reason, std::vector<std::string>& list) {
        list.push_back(name);
        not_run.push_back({{"method", name}, {"task", task}, {"reason", reason}});
      };
      if (!info.capabilities.map) task_not_run("MAP", "does not compute MAP assignments", no_map);
      if (!info.capabilities.marginals) task_not_run("MAR", "does not compute marginals", no_marginals);
      // One row of the table and the JSON: `fill` runs the solver and sets the
      // results, unless the model is outside the method's capabilities or the
      // solver refuses it (then the row says why it was skipped).
      const auto add_row = [&](Row row, nlohmann::ordered_json j, const auto& fill) {
        if (!skip.empty()) {
          row.note = "skipped: " + skip;
          j["skipped"] = skip;
        } else {
          try {
            fill(row, j);
          } catch (const std::exception& e) {
            row.note = std::string("skipped: ") + e.what();
            j["skipped"] = e.what();
          }
        }
        rows.push_back(row);
        json_rows.push_back(std::move(j));
      };
      if (info.capabilities.map) {
        add_row(Row{name, "MAP", "", "", "", "", "", "", "", "", "", "", "", ""}, json_row(name, "MAP"),
                [&](Row& row, nlohmann::ordered_json& j) {
                  const pgm::MapResult r = pgm::make_map_solver(m)->solve(graph);
                  j["energy"] = json_number(r.energy);
                  j["gap"] = exact_map ? json_number(r.energy - exact_map->energy) : nullptr;
                  j["lower_bound"] = json_number(r.lower_bound);
                  j["bound_gap"] = r.lower_bound ? json_number(r.energy - *r.lower_bound) : nullptr;
                  j["truncated_terms"] = r.truncated_terms;
                  j["iterations"] = r.iterations;
                  j["converged"] = r.converged;
                  j["seconds"] = r.seconds;
                  row.energy = fixed(r.energy, 6);
                  row.gap = exact_map ? sci(r.energy - exact_map->energy) : "-";
                  row.bound = r.lower_bound ? fixed(*r.lower_bound, 6) : "-";
                  row.bound_gap = r.lower_bound ? sci(r.energy - *r.lower_bound) : "-";
                  row.truncated = std::to_string(r.truncated_terms);
                  row.log_z = row.mean_tv = row.max_tv = "-";
                  row.iterations = std::to_string(r.iterations);
                  row.converged = r.converged ? "yes" : "no";
                  row.seconds = fixed(r.seconds, 4);
                });
      }
      if (info.capabilities.marginals) {
        add_row(Row{name, "MAR", "-", "-", "-", "-", "-", "", "", "", "", "", "", ""}, json_row(name, "MAR"),
                [&](Row& row, nlohmann::ordered_json& j) {
                  const pgm::MarginalResult r = pgm::make_marginal_solver(m)->solve(graph);
                  j["log_z"] = json_number(r.log_z);
                  j["iterations"] = r.iterations;
                  j["converged"] = r.converged;
                  j["seconds"] = r.seconds;
                  row.log_z = r.log_z ? fixed(*r.log_z, 6) : "-";
                  if (exact) {
                    double sum = 0.0, worst = 0.0;
                    for (std::size_t v = 0; v < r.variable_beliefs.size(); ++v) {
                      const double d = tv(r.variable_beliefs[v], exact->variable_beliefs[v]);
                      sum += d;
                      worst = std::max(worst, d);
                    }
                    const double n = std::max<double>(1.0, static_cast<double>(r.variable_beliefs.size()));
                    row.mean_tv = sci(sum / n);
                    row.max_tv = sci(worst);
                    j["mean_tv"] = sum / n;
                    j["max_tv"] = worst;
                  } else {
                    row.mean_tv = row.max_tv = "-";
                  }
                  row.iterations = std::to_string(r.iterations);
                  row.converged = r.converged ? "yes" : "no";
                  row.seconds = fixed(r.seconds, 4);
                });
      }
    }
    print_table(text, rows);
    const auto list_line = [&](const char* what, const std::vector<std::string>& names) {
      if (names.empty()) return;
      std::string s;
      for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
      text << "not run for " << what << ": " << s << '\n';
    };
    list_line("MAR (no marginals)", no_marginals);
    list_line("MAP (no MAP assignments)", no_map);
    if (exact) {
      text << "\ngap: MAP energy minus the exact minimum; TV: total-variation distance of "
              "each variable's marginal to the exact one (mean and max over variables)\n";
    }
    text << (exact ? "" : "\n")
         << "bound: the method's proven lower bound on the minimal energy; bound gap: energy minus that bound "
            "(0: proven optimal); trunc: non-submodular terms the cuts truncated (then no optimality claim)\n";
    if (!args->json.empty()) {
      doc["rows"] = std::move(json_rows);
      doc["not_run"] = std::move(not_run);
      json_output::write(args->json, doc);
    }
  });
}

}  // namespace pgm_app
