// pgm infer MODEL --task MAR|MAP|PR --method NAME: one inference run, written
// in the UAI solution format, with a summary on stderr and optionally as JSON.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_main.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "method_help.hpp"
#include "pgm/format_error.hpp"
#include "pgm/methods.hpp"
#include "pgm/model_file.hpp"
#include "pgm/output_file.hpp"
#include "pgm/task.hpp"
#include "pgm/uai_format.hpp"

namespace pgm_app {

namespace {

// What one run reports, for the summary line and --json.
struct RunSummary {
  std::optional<double> energy;       // MAP
  std::optional<double> lower_bound;  // MAP, when the method proves one
  std::optional<double> log_z;        // MAR / PR, when the method gives one
  int iterations = 0;
  bool converged = false;
  pgm::StopReason stop_reason = pgm::StopReason::kNone;
  double seconds = 0.0;
  int truncated_terms = 0;
};

std::string number(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

// JSON has no infinities: they are written as the strings "inf" and "-inf".
nlohmann::ordered_json json_number(const std::optional<double>& x) {
  if (!x) return nullptr;
  if (std::isinf(*x)) return *x > 0 ? "inf" : "-inf";
  return *x;
}

std::string summary_line(const RunSummary& r) {
  std::string s;
  if (r.energy) {
    s += "energy " + number(*r.energy) + ", ";
    if (r.lower_bound) {
      s += "lower bound " + number(*r.lower_bound) + " (gap " + number(*r.energy - *r.lower_bound) + "), ";
    }
  }
  if (r.log_z) s += "log Z " + number(*r.log_z) + ", ";
  s += std::to_string(r.iterations) + " iterations (stop: " + pgm::to_string(r.stop_reason) + "), " +
       (r.converged ? "converged" : "not converged");
  if (r.truncated_terms > 0) {
    s += ", " + std::to_string(r.truncated_terms) +
         " non-submodular terms truncated (an upper-bound labelling: no optimality claim)";
  }
  if (r.log_z && *r.log_z == -std::numeric_limits<double>::infinity()) {
    s += ", log Z = -inf: no state of non-zero probability found";
  }
  return s + ", " + std::to_string(r.seconds) + " s";
}

}  // namespace

void add_infer_command(CLI::App& app) {
  struct Args {
    std::string model;
    std::string task = "MAR";
    std::string method = "junction-tree";
    std::string evidence;
    std::string output;
    std::string json;
    std::vector<std::string> params;
    int precision = 0;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("infer", "Run one inference method on a .uai or .fg model and write a UAI solution file");
  cmd->add_option("MODEL", args->model, "Model file (.uai or .fg)")->required();
  cmd->add_option("--task,-t", args->task, "MAR (marginals), PR (log10 Z) or MAP")->capture_default_str();
  cmd->add_option("--method,-m,--inference", args->method,
                  "Inference method: " + method_help::all_names() +
                      " (`pgm methods` describes each; --inference is an older name)")
      ->capture_default_str();
  cmd->add_option("--evidence,-e", args->evidence, "Evidence file (UAI .evid, variables by index)");
  cmd->add_option("--out,--output,-o", args->output, "Solution file to write (default: stdout)");
  cmd->add_option(
      "--json", args->json,
      "Also write the run summary as JSON (format pgm-infer) to this file ('-': stdout, which then needs --out)");
  cmd->add_option("--param,-p", args->params,
                  "Method option key=value (repeatable; the options of each method are listed below)");
  cmd->footer(method_help::options_footer("Methods (--method) and their options (--param key=value):",
                                          [](const pgm::MethodCapabilities&) { return true; }));
  cmd->add_option("--precision", args->precision, "Significant digits of MAR/PR values (0: exact round-trip form)")
      ->capture_default_str()
      ->check(CLI::Range(0, 17));
  cmd->add_flag("--quiet,-q", args->quiet, "No summary on stderr");
  cmd->callback([args]() {
    if (!args->output.empty()) pgm::ensure_not_an_input(args->output, {args->model, args->evidence});
    if (!args->json.empty() && args->json != "-") pgm::ensure_not_an_input(args->json, {args->model, args->evidence});
    if (args->json == "-" && args->output.empty()) {
      throw cli_main::UsageError("--json -: the summary cannot share stdout with the solution; give --out");
    }
    pgm::UaiTask task;
    try {
      task = pgm::parse_uai_task(args->task);
    } catch (const std::invalid_argument& e) {
      throw cli_main::UsageError(std::string("--task: ") + e.what());
    }
    const pgm::Method method = pgm::parse_method(args->method);
    const pgm::MethodParams params = method_help::parse_params<cli_main::UsageError>(args->params, "--param");
    const pgm::LabelledGraph model = pgm::read_model(args->model);
    pgm::FactorGraph graph = model.graph;
    if (!args->evidence.empty()) {
      graph = graph.clamped(pgm::read_uai_evidence(args->evidence, model.graph));
    }
    pgm::UaiSolution solution;
    solution.task = task;
    RunSummary summary;
    pgm::TaskResult run = pgm::solve_task(graph, task, method, params);
    if (run.map) {
      pgm::MapResult& r = *run.map;
      solution.assignment = std::move(r.assignment);
      summary.energy = r.energy;
      summary.lower_bound = r.lower_bound;
      summary.truncated_terms = r.truncated_terms;
      summary.iterations = r.iterations;
      summary.converged = r.converged;
      summary.stop_reason = r.stop_reason;
      summary.seconds = r.seconds;
    } else {
      pgm::MarginalResult& r = *run.marginals;
      if (task == pgm::UaiTask::kPr) {
        solution.log10_z = *r.log_z / std::log(10.0);
      } else {
        solution.marginals = std::move(r.variable_beliefs);
      }
      summary.log_z = r.log_z;
      summary.iterations = r.iterations;
      summary.converged = r.converged;
      summary.stop_reason = r.stop_reason;
      summary.seconds = r.seconds;
    }
    if (args->output.empty()) {
      pgm::write_uai_solution(solution, std::cout, args->precision);
    } else {
      pgm::write_uai_solution(solution, std::filesystem::path(args->output), args->precision);
    }
    if (!args->json.empty()) {
      nlohmann::ordered_json doc = json_output::document("pgm-infer", 1);
      doc["model"] = args->model;
      doc["evidence"] =
          args->evidence.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(args->evidence);
      doc["variables"] = graph.num_variables();
      doc["factors"] = graph.num_factors();
      doc["method"] = pgm::to_string(method);
      nlohmann::ordered_json p = nlohmann::ordered_json::object();
      for (const auto& [k, v] : params) p[k] = v;
      doc["params"] = p;
      doc["task"] = pgm::to_string(task);
      doc["energy"] = json_number(summary.energy);
      doc["lower_bound"] = json_number(summary.lower_bound);
      doc["gap"] = summary.energy && summary.lower_bound ? json_number(*summary.energy - *summary.lower_bound)
                                                         : nlohmann::ordered_json(nullptr);
      doc["log_z"] = json_number(summary.log_z);
      doc["iterations"] = summary.iterations;
      doc["converged"] = summary.converged;
      doc["stop_reason"] = pgm::to_string(summary.stop_reason);
      doc["seconds"] = summary.seconds;
      doc["truncated_terms"] = summary.truncated_terms;
      json_output::write(args->json, doc);
    }
    if (!args->quiet) {
      std::cerr << "pgm infer: " << pgm::to_string(method) << ' ' << pgm::to_string(task) << " on " << args->model
                << " (" << graph.num_variables() << " variables, " << graph.num_factors()
                << " factors): " << summary_line(summary) << '\n';
    }
  });
}

}  // namespace pgm_app
