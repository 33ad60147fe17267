// The Python module `pgm` (docs/pgm/python.md): factor graphs, the .uai / .fg
// readers and writers, and inference through the method registry of
// methods.hpp with the same option parsing as `pgm infer`.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "crf_bindings.hpp"
#include "pgm/factor_graph.hpp"
#include "pgm/format_error.hpp"
#include "pgm/methods.hpp"
#include "pgm/model_file.hpp"
#include "pgm/task.hpp"
#include "pgm/uai_format.hpp"

namespace py = pybind11;

namespace {

// What pgm.infer returns; fields a method does not give are None.
struct InferenceResult {
  std::string task;
  std::string method;
  py::object marginals = py::none();
  py::object log_z = py::none();
  py::object assignment = py::none();
  py::object energy = py::none();
  py::object lower_bound = py::none();
  int iterations = 0;
  bool converged = false;
  std::string stop_reason = "none";
  double last_change = 0.0;
  double seconds = 0.0;
  int truncated_terms = 0;
};

py::object optional_float(const std::optional<double>& x) {
  return x ? py::object(py::float_(*x)) : py::object(py::none());
}

py::array_t<double> to_numpy(const Eigen::ArrayXd& a) {
  py::array_t<double> out(static_cast<py::ssize_t>(a.size()));
  std::copy(a.data(), a.data() + a.size(), out.mutable_data());
  return out;
}

// A factor's table as an array of shape (K_0, ..., K_{n-1}) indexed by the
// labels of its scope, sharing the library's order (first variable fastest),
// i.e. Fortran order.
py::array_t<double> table_to_numpy(const pgm::Factor& f) {
  std::vector<py::ssize_t> shape(f.cardinalities().begin(), f.cardinalities().end());
  py::array_t<double, py::array::f_style> out(shape);
  std::copy(f.log_table().data(), f.log_table().data() + f.log_table().size(), out.mutable_data());
  return out;
}

// Accepts a flat table in the library's order or an array of shape
// (K_0, ..., K_{n-1}) indexed by the scope's labels.
Eigen::ArrayXd table_from_numpy(const pgm::FactorGraph& graph, const std::vector<pgm::VarIndex>& scope,
                                const py::array_t<double, py::array::f_style | py::array::forcecast>& table) {
  for (pgm::VarIndex v : scope) {
    if (v < 0 || v >= graph.num_variables()) {
      throw pgm::ModelError("add_factor: variable " + std::to_string(v) + " does not exist (the graph has " +
                            std::to_string(graph.num_variables()) + ")");
    }
  }
  const std::size_t expected = pgm::table_size(graph, scope);
  bool shaped = table.ndim() == static_cast<py::ssize_t>(scope.size());
  for (std::size_t i = 0; shaped && i < scope.size(); ++i) {
    shaped = table.shape(static_cast<py::ssize_t>(i)) == graph.cardinality(scope[i]);
  }
  const bool flat = table.ndim() == 1 && static_cast<std::size_t>(table.size()) == expected;
  if (!shaped && !flat) {
    std::string want;
    for (pgm::VarIndex v : scope) {
      if (!want.empty()) want += ", ";
      want += std::to_string(graph.cardinality(v));
    }
    std::string got;
    for (py::ssize_t i = 0; i < table.ndim(); ++i) {
      if (i > 0) got += ", ";
      got += std::to_string(table.shape(i));
    }
    throw pgm::ModelError("add_factor: log_table has shape (" + got + "); expected (" + want + ") or (" +
                          std::to_string(expected) + ",)");
  }
  Eigen::ArrayXd out(static_cast<Eigen::Index>(table.size()));
  std::copy(table.data(), table.data() + table.size(), out.data());
  return out;
}

// Python values of **options as the strings `pgm infer --param` takes.
pgm::MethodParams method_params(const py::kwargs& options) {
  pgm::MethodParams params;
  for (const auto& [key, value] : options) {
    // bool first: True would otherwise be written "True".
    std::string text = py::isinstance<py::bool_>(value) ? std::string(1, value.cast<bool>() ? '1' : '0')
                                                        : py::str(value).cast<std::string>();
    params[key.cast<std::string>()] = text;
  }
  return params;
}

pgm::Evidence evidence_from(const py::object& evidence) {
  pgm::Evidence e;
  if (evidence.is_none()) return e;
  for (const auto& [var, value] : evidence.cast<py::dict>()) {
    e.emplace_back(var.cast<pgm::VarIndex>(), value.cast<int>());
  }
  return e;
}

py::dict evidence_to(const pgm::Evidence& evidence) {
  py::dict d;
  for (const auto& [var, value] : evidence) d[py::int_(var)] = py::int_(value);
  return d;
}

InferenceResult infer(const pgm::FactorGraph& graph, const std::string& task_name, const std::string& method_name,
                      const py::object& evidence, const py::kwargs& options) {
  const pgm::UaiTask task = pgm::parse_uai_task(task_name);
  const pgm::Method method = pgm::parse_method(method_name);
  const pgm::MethodParams params = method_params(options);
  const pgm::Evidence observed = evidence_from(evidence);
  pgm::TaskResult run;
  {
    py::gil_scoped_release release;
    if (observed.empty()) {
      run = pgm::solve_task(graph, task, method, params);
    } else {
      run = pgm::solve_task(graph.clamped(observed), task, method, params);
    }
  }
  InferenceResult r;
  r.task = pgm::to_string(task);
  r.method = pgm::to_string(method);
  const pgm::RunStats* stats = nullptr;
  if (run.map) {
    const pgm::MapResult& m = *run.map;
    py::array_t<std::int64_t> a(static_cast<py::ssize_t>(m.assignment.size()));
    std::copy(m.assignment.begin(), m.assignment.end(), a.mutable_data());
    r.assignment = a;
    r.energy = py::float_(m.energy);
    r.lower_bound = optional_float(m.lower_bound);
    r.truncated_terms = m.truncated_terms;
    stats = &m;
  } else {
    const pgm::MarginalResult& m = *run.marginals;
    py::list marginals;
    for (const Eigen::ArrayXd& b : m.variable_beliefs) marginals.append(to_numpy(b));
    r.marginals = marginals;
    r.log_z = optional_float(m.log_z);
    stats = &m;
  }
  r.iterations = stats->iterations;
  r.converged = stats->converged;
  r.stop_reason = pgm::to_string(stats->stop_reason);
  r.last_change = stats->last_change;
  r.seconds = stats->seconds;
  return r;
}

// The C++ side of the call-overhead benchmark (bench/pgm/python_infer_overhead.py):
// wall seconds of `repeats` solve_task calls on `graph`, timed in C++.
double time_solve_task(const pgm::FactorGraph& graph, const std::string& task_name, const std::string& method_name,
                       int repeats, const py::kwargs& options) {
  const pgm::UaiTask task = pgm::parse_uai_task(task_name);
  const pgm::Method method = pgm::parse_method(method_name);
  const pgm::MethodParams params = method_params(options);
  py::gil_scoped_release release;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < repeats; ++r) {
    const pgm::TaskResult run = pgm::solve_task(graph, task, method, params);
    if (!run.map && !run.marginals) throw std::logic_error("solve_task gave no result");
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// An option's default as a Python value of its kind.
py::object typed_default(const pgm::OptionInfo& o) {
  switch (o.kind) {
    case pgm::OptionKind::kInteger: return py::int_(py::str(o.default_value));
    case pgm::OptionKind::kReal: return py::float_(std::stod(o.default_value));
    case pgm::OptionKind::kBoolean: return py::bool_(o.default_value == "1");
    case pgm::OptionKind::kChoice: break;
  }
  return py::str(o.default_value);
}

py::list methods() {
  py::list out;
  for (const pgm::MethodInfo& info : pgm::method_infos()) {
    const pgm::MethodCapabilities& c = info.capabilities;
    py::dict d;
    d["name"] = info.name;
    d["summary"] = info.summary;
    d["map"] = c.map;
    d["marginals"] = c.marginals;
    py::dict caps;
    caps["map"] = c.map;
    caps["marginals"] = c.marginals;
    caps["log_z"] = c.log_z;
    caps["log_z_bound"] = c.log_z_bound;
    caps["lower_bound"] = c.lower_bound;
    caps["pairwise_only"] = c.pairwise_only;
    caps["binary_only"] = c.binary_only;
    caps["exact"] = pgm::to_string(c.exact);
    d["capabilities"] = caps;
    py::dict options;
    for (const pgm::OptionInfo& o : info.options) {
      py::dict od;
      od["name"] = o.name;
      od["kind"] = pgm::to_string(o.kind);
      od["default"] = typed_default(o);
      od["help"] = o.help;
      od["choices"] = py::cast(o.choices);
      options[py::str(o.name)] = od;
    }
    d["options"] = options;
    out.append(d);
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(pgm, m) {
  m.doc() =
      "Discrete graphical models: factor graphs, .uai / .fg files, MAP and marginal inference "
      "(docs/pgm/python.md).";

  py::register_exception<pgm::FormatError>(m, "FormatError", PyExc_ValueError);
  py::register_exception<pgm::OptionsError>(m, "OptionsError", PyExc_ValueError);
  py::register_exception<pgm::ModelError>(m, "ModelError", PyExc_ValueError);

  py::class_<pgm::FactorGraph>(m, "FactorGraph",
                               "A discrete factor graph with log-potential tables. A table of a factor on "
                               "(v0, ..., vn-1) is indexed table[x0, ..., xn-1]; flat, the first variable "
                               "changes fastest (Fortran order).")
      .def(py::init<>())
      .def("add_variable", &pgm::FactorGraph::add_variable, py::arg("cardinality"),
           "Adds a variable with `cardinality` labels; returns its index.")
      .def(
          "add_factor",
          [](pgm::FactorGraph& g, std::vector<pgm::VarIndex> variables,
             const py::array_t<double, py::array::f_style | py::array::forcecast>& log_table) {
            Eigen::ArrayXd table = table_from_numpy(g, variables, log_table);
            return g.add_factor(std::move(variables), std::move(table));
          },
          py::arg("variables"), py::arg("log_table"),
          "Adds a factor of log-potentials on `variables`: an array of shape (K_0, ..., K_n-1) indexed by "
          "their labels, or a flat array with the first variable changing fastest. Returns its index.")
      .def_property_readonly("num_variables", &pgm::FactorGraph::num_variables)
      .def_property_readonly("num_factors", &pgm::FactorGraph::num_factors)
      .def_property_readonly("cardinalities", &pgm::FactorGraph::cardinalities)
      .def(
          "cardinality",
          [](const pgm::FactorGraph& g, pgm::VarIndex v) {
            if (v < 0 || v >= g.num_variables())
              throw py::index_error("variable " + std::to_string(v) + " does not exist");
            return g.cardinality(v);
          },
          py::arg("v"))
      .def(
          "factor_variables",
          [](const pgm::FactorGraph& g, pgm::FactorIndex f) {
            if (f < 0 || f >= g.num_factors()) throw py::index_error("factor " + std::to_string(f) + " does not exist");
            return g.factor(f).scope();
          },
          py::arg("f"), "The scope of factor `f`.")
      .def(
          "factor_table",
          [](const pgm::FactorGraph& g, pgm::FactorIndex f) {
            if (f < 0 || f >= g.num_factors()) throw py::index_error("factor " + std::to_string(f) + " does not exist");
            return table_to_numpy(g.factor(f));
          },
          py::arg("f"), "The log-potentials of factor `f`, shape (K_0, ..., K_n-1).")
      .def("log_score", &pgm::FactorGraph::log_score, py::arg("assignment"),
           "Sum of the log-potentials of `assignment` (one label per variable).")
      .def("energy", &pgm::FactorGraph::energy, py::arg("assignment"), "Minus the log-score.")
      .def("__repr__", [](const pgm::FactorGraph& g) {
        return "<pgm.FactorGraph with " + std::to_string(g.num_variables()) + " variables, " +
               std::to_string(g.num_factors()) + " factors>";
      });

  py::class_<InferenceResult>(m, "InferenceResult", "What pgm.infer returns; None where the method has none.")
      .def_readonly("task", &InferenceResult::task)
      .def_readonly("method", &InferenceResult::method)
      .def_readonly("marginals", &InferenceResult::marginals, "MAR / PR: one array per variable")
      .def_readonly("log_z", &InferenceResult::log_z, "MAR / PR: natural log of Z (exact, estimate or bound)")
      .def_readonly("assignment", &InferenceResult::assignment, "MAP: one label per variable")
      .def_readonly("energy", &InferenceResult::energy, "MAP: minus the log-score of the assignment")
      .def_readonly("lower_bound", &InferenceResult::lower_bound, "MAP: a proven lower bound on the energy")
      .def_readonly("iterations", &InferenceResult::iterations)
      .def_readonly("converged", &InferenceResult::converged)
      .def_readonly("stop_reason", &InferenceResult::stop_reason,
                    "how the run ended: converged, iteration-limit, time-limit, callback, completed, stalled, "
                    "failed, single-pass or exact")
      .def_readonly("last_change", &InferenceResult::last_change)
      .def_readonly("seconds", &InferenceResult::seconds)
      .def_readonly("truncated_terms", &InferenceResult::truncated_terms)
      .def("__repr__", [](const InferenceResult& r) {
        return "<pgm.InferenceResult " + r.method + " " + r.task + ", " + std::to_string(r.iterations) + " iterations" +
               (r.converged ? ", converged>" : ", not converged>");
      });

  m.def(
      "read_model",
      [](const std::filesystem::path& path, bool with_labels) -> py::object {
        pgm::LabelledGraph model = pgm::read_model(path);
        if (!with_labels) return py::cast(std::move(model.graph));
        return py::make_tuple(std::move(model.graph), model.labels);
      },
      py::arg("path"), py::arg("with_labels") = false,
      "Reads a .uai or .fg model. With with_labels, returns (graph, labels): the file's label of each "
      "variable (.fg; for .uai the index).");
  m.def(
      "write_model",
      [](const pgm::FactorGraph& graph, const std::filesystem::path& path,
         std::optional<std::vector<std::int64_t>> labels) {
        const std::vector<std::int64_t> l = labels.value_or(std::vector<std::int64_t>{});
        pgm::write_model(graph, l, path);
      },
      py::arg("graph"), py::arg("path"), py::arg("labels") = py::none(),
      "Writes a .uai or .fg model (by extension); `labels` names the variables of a .fg file.");
  m.def(
      "read_evidence",
      [](const std::filesystem::path& path, const pgm::FactorGraph& graph) {
        return evidence_to(pgm::read_uai_evidence(path, graph));
      },
      py::arg("path"), py::arg("graph"), "Reads a UAI evidence file (.evid) as {variable: label}.");
  m.def("infer", &infer, py::arg("graph"), py::arg("task") = "MAR", py::arg("method") = "junction-tree",
        py::arg("evidence") = py::none(),
        "Runs one inference method (see pgm.methods()) for task MAR, PR or MAP, with `evidence` "
        "{variable: label} clamped and the method's options as keyword arguments, as `pgm infer` "
        "--param key=value takes them.");
  m.def("methods", &methods,
        "Every inference method of the registry: name, summary, map and marginals (bools), capabilities (map, "
        "marginals, log_z, log_z_bound, lower_bound, pairwise_only, binary_only: bools; exact: 'no', 'trees', "
        "'submodular' or 'always') and options (a dict by name of name, kind, default, help, choices).");

  m.def("_time_solve_task", &time_solve_task, py::arg("graph"), py::arg("task"), py::arg("method"), py::arg("repeats"),
        "Benchmark helper: wall seconds of `repeats` runs of the C++ solve behind infer (no evidence), "
        "timed in C++.");

  add_crf_bindings(m);
}
