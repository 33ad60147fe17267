// pgm infer MODEL --task MAR|MAP|PR --method NAME: one inference run, written
// in the UAI solution format.
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "pgm/format_error.hpp"
#include "pgm/methods.hpp"
#include "pgm/model_file.hpp"
#include "pgm/output_file.hpp"
#include "pgm/uai_format.hpp"

namespace pgm_app {

namespace {

pgm::MethodParams parse_params(const std::vector<std::string>& items) {
  pgm::MethodParams params;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("--param '" + item + "': expected key=value");
    }
    params[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return params;
}

}  // namespace

void add_infer_command(CLI::App& app) {
  struct Args {
    std::string model;
    std::string task = "MAR";
    std::string method = "junction-tree";
    std::string evidence;
    std::string output;
    std::vector<std::string> params;
    int precision = 0;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "infer", "Run one inference method on a .uai or .fg model and write a UAI solution file");
  cmd->add_option("MODEL", args->model, "Model file (.uai or .fg)")->required();
  cmd->add_option("--task,-t", args->task, "MAR (marginals), PR (log10 Z) or MAP")
      ->capture_default_str();
  cmd->add_option("--method,-m", args->method, "Inference method (see `pgm compare --help`)")
      ->capture_default_str();
  cmd->add_option("--evidence,-e", args->evidence, "Evidence file (UAI .evid, variables by index)");
  cmd->add_option("--output,-o", args->output, "Solution file to write (default: stdout)");
  cmd->add_option("--param,-p", args->params, "Method parameter key=value (repeatable)");
  cmd->add_option("--precision", args->precision,
                  "Significant digits of MAR/PR values (0: exact round-trip form)")
      ->capture_default_str()
      ->check(CLI::Range(0, 17));
  cmd->add_flag("--quiet,-q", args->quiet, "No summary on stderr");
  cmd->callback([args]() {
    if (!args->output.empty()) pgm::ensure_not_an_input(args->output, {args->model, args->evidence});
    pgm::UaiTask task;
    try {
      task = pgm::parse_uai_task(args->task);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--task: ") + e.what());
    }
    const pgm::Method method = pgm::parse_method(args->method);
    const pgm::MethodParams params = parse_params(args->params);
    const pgm::LabelledGraph model = pgm::read_model(args->model);
    pgm::FactorGraph graph = model.graph;
    if (!args->evidence.empty()) {
      graph = graph.clamped(pgm::read_uai_evidence(args->evidence, model.graph));
    }
    pgm::UaiSolution solution;
    solution.task = task;
    std::string summary;
    if (task == pgm::UaiTask::kMap) {
      const auto solver = pgm::make_map_solver(method, params);
      pgm::MapResult r = solver->solve(graph);
      solution.assignment = std::move(r.assignment);
      summary = "energy " + std::to_string(r.energy) + ", " + std::to_string(r.iterations) +
                " iterations, " + (r.converged ? "converged" : "not converged") + ", " +
                std::to_string(r.seconds) + " s";
    } else {
      const auto solver = pgm::make_marginal_solver(method, params);
      pgm::MarginalResult r = solver->solve(graph);
      if (task == pgm::UaiTask::kPr) {
        if (!r.log_z) {
          throw std::invalid_argument(pgm::to_string(method) +
                                      " gives no estimate of log Z (task PR)");
        }
        solution.log10_z = *r.log_z / std::log(10.0);
      } else {
        solution.marginals = std::move(r.variable_beliefs);
      }
      summary = (r.log_z ? "log Z " + std::to_string(*r.log_z) + ", " : std::string()) +
                std::to_string(r.iterations) + " iterations, " +
                (r.converged ? "converged" : "not converged") + ", " + std::to_string(r.seconds) +
                " s";
    }
    if (args->output.empty()) {
      pgm::write_uai_solution(solution, std::cout, args->precision);
    } else {
      pgm::write_uai_solution(solution, std::filesystem::path(args->output), args->precision);
    }
    if (!args->quiet) {
      std::cerr << "pgm infer: " << pgm::to_string(method) << ' ' << pgm::to_string(task) << " on "
                << args->model << " (" << graph.num_variables() << " variables, "
                << graph.num_factors() << " factors): " << summary << '\n';
    }
  });
}

}  // namespace pgm_app
