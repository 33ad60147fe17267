// The CRF side of the Python module `pgm` (docs/pgm/python.md, "CRFs"):
// datasets, training, prediction and cross-validation through the pipeline of
// pgm/crf_pipeline.hpp that `pgm train`, `pgm predict` and `pgm crossval` run.
#include "crf_bindings.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "pgm/crf_dataset.hpp"
#include "pgm/crf_graph.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/crf_pipeline.hpp"
#include "pgm/evaluation.hpp"
#include "pgm/format_error.hpp"

namespace py = pybind11;

namespace {

// A dataset and the name its errors give it (the file, or "<dataset>").
struct Dataset {
  pgm::CrfDataset data;
  std::string source;
};

// A model and how it was trained (written with it by save()).
struct Model {
  pgm::CrfModel model;
  std::optional<pgm::TrainingSummary> training;
  std::string variant;
};

struct Prediction {
  std::string method;
  py::object marginals_method = py::none();
  py::list labels;
  py::object marginals = py::none();
  py::array_t<double> energies;
  py::list class_names;
  std::size_t dropped_edges = 0;
};

struct Scores {
  std::string method;
  int graphs = 0;
  int correct = 0;
  int total = 0;
  double accuracy = 0.0;
  double macro_f1 = 0.0;
  double mean_energy = 0.0;
  double seconds_per_graph = 0.0;
};

struct FoldResult {
  int number = 0;
  std::string test_group;
  std::vector<int> train_graphs;
  std::vector<int> test_graphs;
  double train_seconds = 0.0;
  double l2_node = 0.0;
  double l2_edge = 0.0;
  std::string variant;
  std::vector<Scores> methods;
  double accuracy = 0.0;
  int correct = 0;
  int total = 0;
};

struct CrossvalResult {
  std::string scheme;
  std::size_t graphs = 0;
  int weights = 0;
  std::vector<FoldResult> folds;
  std::vector<Scores> methods;
  double accuracy = 0.0;
  int correct = 0;
  int total = 0;
  double mean_train_seconds = 0.0;
};

Scores scores_of(const pgm::MethodScores& s) {
  return Scores{s.method, s.graphs, s.correct, s.total, s.accuracy, s.macro_f1, s.mean_energy, s.seconds_per_graph};
}

template <typename T>
py::array_t<std::int64_t> int_array(const std::vector<T>& v) {
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

// Shortest text that reads back as the same double.
std::string number_text(double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, ptr);
}

// --- options by keyword ------------------------------------------------------

[[noreturn]] void bad_option(const std::string& key, const std::string& expected) {
  throw pgm::OptionsError("option '" + key + "': expected " + expected);
}

bool as_bool(const std::string& key, const py::handle& v) {
  if (!py::isinstance<py::bool_>(v)) bad_option(key, "True or False");
  return v.cast<bool>();
}

std::string as_string(const std::string& key, const py::handle& v) {
  if (!py::isinstance<py::str>(v)) bad_option(key, "a string");
  return v.cast<std::string>();
}

double as_double(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
    bad_option(key, "a number");
  return v.cast<double>();
}

long long as_int(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) bad_option(key, "an integer");
  return v.cast<long long>();
}

int as_int32(const std::string& key, const py::handle& v) {
  const long long x = as_int(key, v);
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()) bad_option(key, "a smaller integer");
  return static_cast<int>(x);
}

// A list of strings, or one string of comma-separated items (as the flag).
std::vector<std::string> as_strings(const std::string& key, const py::handle& v, bool split_commas) {
  std::vector<std::string> out;
  if (py::isinstance<py::str>(v)) {
    const std::string s = v.cast<std::string>();
    if (!split_commas) return {s};
    std::stringstream in(s);
    std::string item;
    while (std::getline(in, item, ',')) out.push_back(item);
    return out;
  }
  if (!py::isinstance<py::sequence>(v)) bad_option(key, "a string or a list of strings");
  for (const py::handle item : v.cast<py::sequence>()) out.push_back(as_string(key, item));
  return out;
}

std::vector<double> as_doubles(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::str>(v)) {
    std::vector<double> out;
    for (const std::string& item : as_strings(key, v, true)) {
      std::size_t used = 0;
      double x = 0.0;
      try {
        x = std::stod(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != item.size()) bad_option(key, "numbers, found '" + item + "'");
      out.push_back(x);
    }
    return out;
  }
  if (!py::isinstance<py::sequence>(v)) bad_option(key, "a list of numbers");
  std::vector<double> out;
  for (const py::handle item : v.cast<py::sequence>()) out.push_back(as_double(key, item));
  return out;
}

// "auto" or a number, as --l2-node takes it.
std::string as_strength(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  return number_text(as_double(key, v));
}

const char* const kTrainOptionNames =
    "unary_mode, node_bias, edge_bias, ties, bias_tie, tie, no_standardize, unary_only, l2, l2_node, l2_edge, "
    "select_ties, inner_folds, select_by, select_rule, select_default, select_score, select_marginals, l2_grid_node, "
    "l2_grid_edge, "
    "objective, max_clique_states, "
    "loss_augmented_method, class_weights, algorithm, ftol_rel, max_evaluations, max_seconds, threads, quiet";

// Sets the field of `o` named by `key` (the flag's name, dashes as
// underscores); false when no such option.
bool set_train_option(pgm::CrfTrainOptions& o, bool& quiet, const std::string& key, const py::handle& v) {
  if (key == "unary_mode")
    o.unary_mode = as_string(key, v);
  else if (key == "node_bias")
    o.node_bias = as_bool(key, v);
  else if (key == "edge_bias")
    o.edge_bias = as_bool(key, v);
  else if (key == "ties")
    o.default_tie = as_string(key, v);
  else if (key == "bias_tie")
    o.bias_tie = as_string(key, v);
  else if (key == "tie")
    o.ties = as_strings(key, v, false);
  else if (key == "no_standardize")
    o.no_standardize = as_bool(key, v);
  else if (key == "unary_only")
    o.unary_only = as_bool(key, v);
  else if (key == "l2")
    o.l2 = v.is_none() ? std::nullopt : std::optional<double>(as_double(key, v));
  else if (key == "l2_node")
    o.l2_node = as_strength(key, v);
  else if (key == "l2_edge")
    o.l2_edge = as_strength(key, v);
  else if (key == "select_ties")
    o.select_ties = as_strings(key, v, true);
  else if (key == "inner_folds")
    o.inner_folds = as_int32(key, v);
  else if (key == "select_by")
    o.select_by = as_string(key, v);
  else if (key == "select_rule")
    o.select_rule = as_string(key, v);
  else if (key == "select_default") {
    const std::vector<double> d = as_doubles(key, v);
    if (d.size() != 2) throw pgm::OptionsError("option 'select_default': expected two strengths, (node, edge)");
    o.select_default = {d[0], d[1]};
  } else if (key == "select_score")
    o.select_score = as_string(key, v);
  else if (key == "select_marginals")
    o.select_marginals = as_string(key, v);
  else if (key == "l2_grid_node")
    o.grid_l2_node = as_doubles(key, v);
  else if (key == "l2_grid_edge")
    o.grid_l2_edge = as_doubles(key, v);
  else if (key == "objective")
    o.objective = as_string(key, v);
  else if (key == "max_clique_states") {
    const long long x = as_int(key, v);
    if (x <= 0) bad_option(key, "a positive integer");
    o.max_clique_states = static_cast<std::uint64_t>(x);
  } else if (key == "loss_augmented_method")
    o.loss_augmented_method = as_string(key, v);
  else if (key == "class_weights")
    o.class_weights = as_string(key, v);
  else if (key == "algorithm")
    o.algorithm = as_string(key, v);
  else if (key == "ftol_rel")
    o.ftol_rel = as_double(key, v);
  else if (key == "max_evaluations")
    o.max_evaluations = as_int32(key, v);
  else if (key == "max_seconds")
    o.max_seconds = as_double(key, v);
  else if (key == "threads")
    o.threads = as_int32(key, v);
  else if (key == "quiet")
    quiet = as_bool(key, v);
  else
    return false;
  return true;
}

struct TrainSetup {
  pgm::CrfTrainOptions options;
  bool quiet = true;  // Python's default: no progress lines on stderr
};

TrainSetup train_setup(const py::kwargs& kwargs, const char* function) {
  TrainSetup s;
  for (const auto& [k, v] : kwargs) {
    const std::string key = k.cast<std::string>();
    if (!set_train_option(s.options, s.quiet, key, v))
      throw pgm::OptionsError(std::string(function) + ": unknown option '" + key + "'; options: " + kTrainOptionNames);
  }
  s.options.validate();
  return s;
}

// Progress lines on stderr, like `pgm train` (the first evaluations, then
// about five lines a second); none when quiet. Runs without the GIL.
pgm::TrainingCallback progress_lines(bool quiet, const std::string& label) {
  if (quiet) return {};
  return pgm::progress_line_printer(std::cerr, label);
}

// Method parameters: every keyword goes to every method run (as --param
// KEY=VALUE), `param` adds CLI specs (KEY=VALUE or METHOD:KEY=VALUE).
std::vector<std::string> param_specs(const py::object& param, const py::kwargs& options) {
  std::vector<std::string> specs;
  if (!param.is_none()) specs = as_strings("param", param, false);
  for (const auto& [k, v] : options) {
    const std::string text =
        py::isinstance<py::bool_>(v) ? std::string(1, v.cast<bool>() ? '1' : '0') : py::str(v).cast<std::string>();
    specs.push_back(k.cast<std::string>() + "=" + text);
  }
  return specs;
}

// --- conversions -------------------------------------------------------------

py::list node_types_of(const std::vector<pgm::NodeType>& types, bool model) {
  py::list out;
  for (const pgm::NodeType& t : types) {
    py::dict d;
    d["name"] = t.name;
    d["classes"] = t.classes;
    d["features"] = t.features;
    if (model) {
      d["bias"] = t.bias;
      d["unary_mode"] = pgm::to_string(t.unary_mode);
    }
    out.append(d);
  }
  return out;
}

py::list edge_types_of(const std::vector<pgm::EdgeType>& types, const std::vector<pgm::NodeType>& node_types,
                       bool model) {
  py::list out;
  for (const pgm::EdgeType& e : types) {
    py::dict d;
    d["name"] = e.name;
    d["first"] = node_types[static_cast<std::size_t>(e.first)].name;
    d["second"] = node_types[static_cast<std::size_t>(e.second)].name;
    d["features"] = e.features;
    if (model) d["bias"] = e.bias;
    out.append(d);
  }
  return out;
}

py::object strength_object(double v) {
  if (v == pgm::kNoEdges) return py::str("no edges");
  return py::float_(v);
}

py::dict training_dict(const pgm::TrainingSummary& s) {
  py::dict d;
  d["objective"] = s.objective;
  d["algorithm"] = s.algorithm;
  d["termination"] = s.termination;
  d["success"] = s.success;
  d["iterations"] = s.iterations;
  d["evaluations"] = s.evaluations;
  d["initial_objective"] = s.initial_objective;
  d["final_objective"] = s.final_objective;
  d["gradient_norm"] = s.gradient_norm;
  d["seconds"] = s.seconds;
  d["num_graphs"] = s.num_graphs;
  d["num_parameters"] = s.num_parameters;
  d["l2_node"] = strength_object(s.l2_node);
  d["l2_edge"] = strength_object(s.l2_edge);
  d["class_weights"] = s.class_weights;
  if (s.selection) {
    py::dict sel;
    sel["scheme"] = s.selection->scheme;
    sel["folds"] = s.selection->folds;
    sel["solver"] = s.selection->solver;
    sel["rule"] = pgm::to_string(s.selection->rule);
    sel["default_strengths"] =
        py::make_tuple(s.selection->default_strengths.l2_node, s.selection->default_strengths.l2_edge);
    sel["score"] = pgm::to_string(s.selection->score);
    sel["marginal_solver"] = s.selection->marginal_solver;
    sel["chosen"] = s.selection->chosen;
    sel["note"] = s.selection->note;
    py::list cands;
    for (const pgm::SelectionCandidate& c : s.selection->candidates) {
      py::dict cd;
      cd["variant"] = c.variant;
      cd["l2_node"] = strength_object(c.l2_node);
      cd["l2_edge"] = strength_object(c.l2_edge);
      cd["correct"] = c.correct;
      cd["total"] = c.total;
      cd["accuracy"] = c.accuracy();
      cd["log_loss"] = c.log_loss();
      cd["fold_log_loss_sum"] = c.fold_log_loss_sum;
      cd["standard_error"] = c.standard_error(s.selection->score);
      cd["fold_correct"] = c.fold_correct;
      cd["fold_total"] = c.fold_total;
      cands.append(cd);
    }
    sel["candidates"] = cands;
    d["selection"] = sel;
  } else {
    d["selection"] = py::none();
  }
  return d;
}

Prediction to_prediction(const pgm::CrfModel& model, const pgm::CrfPrediction& p) {
  Prediction out;
  out.method = p.method;
  if (!p.marginals_method.empty()) out.marginals_method = py::str(p.marginals_method);
  out.dropped_edges = p.dropped_edges;
  out.energies = py::array_t<double>(static_cast<py::ssize_t>(p.predictions.size()));
  int width = 0;
  for (const pgm::NodeType& t : model.node_types()) width = std::max(width, t.num_classes());
  py::list marginals;
  for (std::size_t g = 0; g < p.predictions.size(); ++g) {
    const pgm::CrfGraphPrediction& gp = p.predictions[g];
    const pgm::CrfGraph& graph = p.graphs[g].graph;
    out.energies.mutable_at(static_cast<py::ssize_t>(g)) = gp.energy;
    out.labels.append(int_array(gp.labels));
    py::list names;
    for (std::size_t i = 0; i < graph.nodes.size(); ++i)
      names.append(model.node_type(graph.nodes[i].type).classes[static_cast<std::size_t>(gp.labels[i])]);
    out.class_names.append(names);
    if (!gp.marginals.empty()) {
      // One row per node; a node type with fewer classes than the widest
      // leaves NaN in the columns past its own.
      py::array_t<double> m({static_cast<py::ssize_t>(graph.nodes.size()), static_cast<py::ssize_t>(width)});
      auto r = m.mutable_unchecked<2>();
      for (std::size_t i = 0; i < graph.nodes.size(); ++i)
        for (int k = 0; k < width; ++k)
          r(static_cast<py::ssize_t>(i), k) =
              k < gp.marginals[i].size() ? gp.marginals[i](k) : std::numeric_limits<double>::quiet_NaN();
      marginals.append(m);
    }
  }
  if (!p.marginals_method.empty()) out.marginals = marginals;
  return out;
}

Prediction predict(const Model& m, const Dataset& ds, const std::string& method, const py::object& marginals,
                   const py::object& param, const py::kwargs& options) {
  pgm::CrfPredictOptions o;
  o.method = method;
  if (!marginals.is_none()) o.marginals = as_string("marginals", marginals);
  o.params = param_specs(param, options);
  pgm::CrfPrediction p;
  {
    py::gil_scoped_release release;
    const pgm::CrfPredictor predictor(o);
    p = predictor.predict(m.model, ds.data, ds.source);
  }
  return to_prediction(m.model, p);
}

Model train(const Dataset& ds, const py::kwargs& kwargs) {
  const TrainSetup s = train_setup(kwargs, "train");
  pgm::SelectedModel fitted;
  {
    py::gil_scoped_release release;
    fitted = pgm::train_crf(ds.data, s.options, ds.source, progress_lines(s.quiet, ""));
  }
  return Model{std::move(fitted.model), std::move(fitted.training), std::move(fitted.variant)};
}

CrossvalResult crossval(const Dataset& ds, int folds, const py::object& methods, const py::object& param,
                        const py::kwargs& kwargs) {
  const TrainSetup s = train_setup(kwargs, "crossval");
  std::string list = "icm";
  if (!methods.is_none()) {
    list.clear();
    for (const std::string& name : as_strings("methods", methods, true)) list += (list.empty() ? "" : ",") + name;
  }
  const std::vector<std::string> specs = param_specs(param, py::kwargs());
  pgm::CrfCrossvalResult r;
  {
    py::gil_scoped_release release;
    const std::vector<pgm::Method> method_list = pgm::parse_crf_method_list(list);
    const std::vector<pgm::NamedMapSolver> solvers = pgm::make_crf_map_solvers(method_list, specs);
    pgm::CrfCrossvalHooks hooks;
    const bool quiet = s.quiet;
    hooks.progress = [quiet](int number, std::size_t count) {
      return progress_lines(quiet, "[fold " + std::to_string(number) + "/" + std::to_string(count) + "] ");
    };
    r = pgm::crossval_crf(ds.data, s.options, solvers, ds.source, folds, hooks);
  }
  CrossvalResult out;
  out.scheme = r.plan.scheme;
  out.graphs = r.plan.graphs;
  out.weights = r.plan.weights;
  out.mean_train_seconds = r.mean_train_seconds;
  for (const pgm::MethodScores& m : r.total) out.methods.push_back(scores_of(m));
  out.accuracy = out.methods.front().accuracy;
  out.correct = out.methods.front().correct;
  out.total = out.methods.front().total;
  for (const pgm::CrfFoldOutcome& f : r.folds) {
    FoldResult fr;
    fr.number = f.number;
    fr.test_group = f.fold.test_group;
    fr.train_graphs = f.fold.train;
    fr.test_graphs = f.fold.test;
    fr.train_seconds = f.train_seconds;
    fr.l2_node = f.training.l2_node;
    fr.l2_edge = f.training.l2_edge;
    fr.variant = f.variant;
    for (const pgm::MethodScores& m : f.scores) fr.methods.push_back(scores_of(m));
    fr.accuracy = fr.methods.front().accuracy;
    fr.correct = fr.methods.front().correct;
    fr.total = fr.methods.front().total;
    out.folds.push_back(std::move(fr));
  }
  return out;
}

Model load_model(const std::filesystem::path& path) {
  pgm::CrfModelFile f = pgm::read_crf_model(path);
  return Model{std::move(f.model), std::move(f.training), {}};
}

// --- datasets built from arrays ------------------------------------------------

[[noreturn]] void bad_graph(const std::string& what) { throw py::value_error("Dataset.add_graph: " + what); }

// Index of the node type named by `v` (a name or an index).
int node_type_index(const std::vector<pgm::NodeType>& types, const py::handle& v, const std::string& what) {
  if (py::isinstance<py::str>(v)) {
    const std::string name = v.cast<std::string>();
    for (std::size_t t = 0; t < types.size(); ++t)
      if (types[t].name == name) return static_cast<int>(t);
    throw py::value_error(what + ": unknown node type '" + name + "'");
  }
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
    throw py::value_error(what + ": expected a node type name or index");
  const long long t = v.cast<long long>();
  if (t < 0 || t >= static_cast<long long>(types.size()))
    throw py::value_error(what + ": node type index " + std::to_string(t) + " out of range [0, " +
                          std::to_string(types.size()) + ")");
  return static_cast<int>(t);
}

std::vector<std::string> string_list(const py::dict& d, const char* key, const std::string& what) {
  if (!d.contains(key)) return {};
  std::vector<std::string> out;
  for (const py::handle& s : py::iter(d[key])) {
    if (!py::isinstance<py::str>(s)) throw py::value_error(what + ": '" + key + "' must list strings");
    out.push_back(s.cast<std::string>());
  }
  return out;
}

// The schema of a Dataset built in Python: node types {name, classes,
// features} and edge types {name, first, second, features}, checked as the
// dataset reader checks its node_type and edge_type records.
pgm::CrfSchema schema_of(const py::iterable& node_types, const py::iterable& edge_types) {
  pgm::CrfSchema s;
  for (const py::handle& h : node_types) {
    const std::string what = "node type " + std::to_string(s.node_types.size());
    if (!py::isinstance<py::dict>(h)) throw py::value_error(what + ": expected a dict {name, classes, features}");
    const py::dict d = py::reinterpret_borrow<py::dict>(h);
    pgm::NodeType t;
    if (!d.contains("name") || !py::isinstance<py::str>(d["name"])) throw py::value_error(what + ": needs a 'name'");
    t.name = d["name"].cast<std::string>();
    t.classes = string_list(d, "classes", "node type '" + t.name + "'");
    t.features = string_list(d, "features", "node type '" + t.name + "'");
    if (t.classes.empty()) throw py::value_error("node type '" + t.name + "' has no classes");
    for (std::size_t a = 0; a < t.classes.size(); ++a) {
      if (t.classes[a] == "?")
        throw py::value_error("node type '" + t.name + "': '?' is not a class name (it marks a node without a class)");
      for (std::size_t b = 0; b < a; ++b)
        if (t.classes[a] == t.classes[b])
          throw py::value_error("node type '" + t.name + "': class '" + t.classes[a] + "' listed twice");
    }
    for (const pgm::NodeType& o : s.node_types)
      if (o.name == t.name) throw py::value_error("node type '" + t.name + "' declared twice");
    s.node_types.push_back(std::move(t));
  }
  if (s.node_types.empty()) throw py::value_error("Dataset: at least one node type is needed");
  for (const py::handle& h : edge_types) {
    const std::string what = "edge type " + std::to_string(s.edge_types.size());
    if (!py::isinstance<py::dict>(h)) throw py::value_error(what + ": expected a dict {name, first, second, features}");
    const py::dict d = py::reinterpret_borrow<py::dict>(h);
    pgm::EdgeType e;
    if (!d.contains("name") || !py::isinstance<py::str>(d["name"])) throw py::value_error(what + ": needs a 'name'");
    e.name = d["name"].cast<std::string>();
    if (!d.contains("first") || !d.contains("second"))
      throw py::value_error("edge type '" + e.name + "': needs 'first' and 'second' (its endpoint node types)");
    e.first = node_type_index(s.node_types, d["first"], "edge type '" + e.name + "'");
    e.second = node_type_index(s.node_types, d["second"], "edge type '" + e.name + "'");
    e.features = string_list(d, "features", "edge type '" + e.name + "'");
    for (const pgm::EdgeType& o : s.edge_types)
      if (o.name == e.name) throw py::value_error("edge type '" + e.name + "' declared twice");
    s.edge_types.push_back(std::move(e));
  }
  return s;
}

// Rows of a 2-D array, or of a sequence of 1-D arrays (rows of different
// lengths); None gives `count` empty rows.
std::vector<std::vector<double>> rows_of(const py::object& v, std::size_t count, const std::string& what) {
  std::vector<std::vector<double>> rows(count);
  if (v.is_none()) return rows;
  if (py::isinstance<py::array>(v) && py::reinterpret_borrow<py::array>(v).ndim() == 2) {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
    if (!a) bad_graph(what + ": expected numbers");
    if (static_cast<std::size_t>(a.shape(0)) != count)
      bad_graph(what + ": " + std::to_string(a.shape(0)) + " rows for " + std::to_string(count));
    for (std::size_t i = 0; i < count; ++i) rows[i].assign(a.data(i, 0), a.data(i, 0) + a.shape(1));
  } else {
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(v);
    if (seq.size() != count) bad_graph(what + ": " + std::to_string(seq.size()) + " rows for " + std::to_string(count));
    for (std::size_t i = 0; i < count; ++i) {
      const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(seq[i]);
      if (!a || a.ndim() > 1) bad_graph(what + ", row " + std::to_string(i) + ": expected a 1-D array of numbers");
      rows[i].assign(a.data(), a.data() + a.size());
    }
  }
  for (std::size_t i = 0; i < count; ++i)
    for (double x : rows[i])
      if (!std::isfinite(x)) bad_graph(what + ", row " + std::to_string(i) + ": a value is not finite");
  return rows;
}

std::vector<long long> ints_of(const py::object& v, const std::string& what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  if (!a || a.ndim() > 1) bad_graph(what + ": expected a 1-D array of integers");
  std::vector<long long> out;
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    const double x = a.data()[i];
    if (!std::isfinite(x) || x != std::floor(x) || std::fabs(x) > 1e15) bad_graph(what + ": expected integers");
    out.push_back(static_cast<long long>(x));
  }
  return out;
}

// Appends one labelled graph to `ds` from arrays, checked as the dataset
// reader checks node and edge records; returns the graph's index.
std::size_t add_graph(Dataset& ds, const py::object& node_types, const py::object& node_features,
                      const py::object& edges, const py::object& edge_types, const py::object& edge_features,
                      const py::object& labels, const std::string& group, const py::object& confidences) {
  const pgm::CrfSchema& s = ds.data.schema;
  pgm::LabelledCrfGraph g;
  g.group = group;
  if (group.empty() || group.find_first_of(" \t\r\n") != std::string::npos)
    bad_graph("group '" + group + "' must be a non-empty word (no blanks)");
  std::vector<int> types;
  for (long long t : ints_of(node_types, "node_types")) {
    if (t < 0 || t >= static_cast<long long>(s.node_types.size()))
      bad_graph("node_types: index " + std::to_string(t) + " out of range [0, " + std::to_string(s.node_types.size()) +
                ")");
    types.push_back(static_cast<int>(t));
  }
  const std::size_t n = types.size();
  const auto features = rows_of(node_features, n, "node_features");
  const auto conf = rows_of(confidences, n, "confidences");
  for (std::size_t i = 0; i < n; ++i) {
    const pgm::NodeType& nt = s.node_types[static_cast<std::size_t>(types[i])];
    pgm::CrfNode node;
    node.type = types[i];
    node.features = features[i];
    if (node.features.size() != nt.features.size())
      bad_graph("node " + std::to_string(i) + " has " + std::to_string(node.features.size()) +
                " features, node type '" + nt.name + "' declares " + std::to_string(nt.features.size()));
    node.confidence = conf[i];
    if (!node.confidence.empty()) {
      if (node.confidence.size() != nt.classes.size())
        bad_graph("node " + std::to_string(i) + " has " + std::to_string(node.confidence.size()) +
                  " confidences, node type '" + nt.name + "' has " + std::to_string(nt.classes.size()) + " classes");
      for (double c : node.confidence)
        if (c < 0.0) bad_graph("node " + std::to_string(i) + ": negative confidence");
    }
    g.graph.nodes.push_back(std::move(node));
  }
  g.labels.assign(n, pgm::kUnlabelled);
  if (!labels.is_none()) {
    const std::vector<long long> l = ints_of(labels, "labels");
    if (l.size() != n) bad_graph("labels: " + std::to_string(l.size()) + " labels for " + std::to_string(n) + " nodes");
    for (std::size_t i = 0; i < n; ++i) {
      const int k = s.node_types[static_cast<std::size_t>(types[i])].num_classes();
      if (l[i] < -1 || l[i] >= k)
        bad_graph("node " + std::to_string(i) + ": label " + std::to_string(l[i]) + " out of range [0, " +
                  std::to_string(k) + ") (-1: no class)");
      g.labels[i] = static_cast<int>(l[i]);
    }
  }
  if (!edges.is_none()) {
    const auto a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(edges);
    if (!a || (!(a.ndim() == 2 && a.shape(1) == 2) && !(a.ndim() == 1 && a.size() == 0)))
      bad_graph("edges: expected an array of shape (m, 2) of node indices");
    const std::size_t m = a.ndim() == 2 ? static_cast<std::size_t>(a.shape(0)) : 0;
    std::vector<long long> et(m, 0);
    if (!edge_types.is_none()) {
      et = ints_of(edge_types, "edge_types");
      if (et.size() != m)
        bad_graph("edge_types: " + std::to_string(et.size()) + " for " + std::to_string(m) + " edges");
    } else if (m > 0 && s.edge_types.size() != 1) {
      bad_graph("edge_types is needed: the dataset has " + std::to_string(s.edge_types.size()) + " edge types");
    }
    const auto ef = rows_of(edge_features, m, "edge_features");
    for (std::size_t j = 0; j < m; ++j) {
      pgm::CrfEdge e;
      const long long u = a.at(j, 0), v = a.at(j, 1);
      if (u < 0 || v < 0 || u >= static_cast<long long>(n) || v >= static_cast<long long>(n))
        bad_graph("edge " + std::to_string(j) + ": endpoint out of range [0, " + std::to_string(n) + ")");
      if (u == v) bad_graph("edge " + std::to_string(j) + " from node " + std::to_string(u) + " to itself");
      if (et[j] < 0 || et[j] >= static_cast<long long>(s.edge_types.size()))
        bad_graph("edge " + std::to_string(j) + ": edge type index " + std::to_string(et[j]) + " out of range");
      e.first = static_cast<int>(u);
      e.second = static_cast<int>(v);
      e.type = static_cast<int>(et[j]);
      const pgm::EdgeType& t = s.edge_types[static_cast<std::size_t>(e.type)];
      if (types[static_cast<std::size_t>(u)] != t.first || types[static_cast<std::size_t>(v)] != t.second)
        bad_graph("edge " + std::to_string(j) + ": endpoint node types do not match edge type '" + t.name + "'");
      e.features = ef[j];
      if (e.features.size() != t.features.size())
        bad_graph("edge " + std::to_string(j) + " has " + std::to_string(e.features.size()) + " features, edge type '" +
                  t.name + "' declares " + std::to_string(t.features.size()));
      g.graph.edges.push_back(std::move(e));
    }
  } else if (!edge_types.is_none() || !edge_features.is_none()) {
    bad_graph("edge_types or edge_features given without edges");
  }
  ds.data.graphs.push_back(std::move(g));
  return ds.data.graphs.size() - 1;
}

// `pgm evaluate`: the MAP accuracy of each method over the dataset's graphs.
std::vector<Scores> evaluate(const Model& m, const Dataset& ds, const py::object& methods, const py::object& param,
                             const py::kwargs& options) {
  std::string list = "icm";
  if (!methods.is_none()) {
    list.clear();
    for (const std::string& name : as_strings("methods", methods, true)) list += (list.empty() ? "" : ",") + name;
  }
  const std::vector<std::string> specs = param_specs(param, options);
  std::vector<pgm::MethodScores> scores;
  {
    py::gil_scoped_release release;
    const std::vector<pgm::Method> method_list = pgm::parse_crf_method_list(list);
    const std::vector<pgm::NamedMapSolver> solvers = pgm::make_crf_map_solvers(method_list, specs);
    const std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds.data, m.model);
    scores = pgm::evaluate_methods(m.model, graphs, solvers);
  }
  std::vector<Scores> out;
  for (const pgm::MethodScores& s : scores) out.push_back(scores_of(s));
  return out;
}

}  // namespace

void add_crf_bindings(py::module_& m) {
  py::class_<Dataset>(m, "Dataset",
                      "Labelled scene graphs of a pgm-crf-dataset file (docs/pgm/training.md, \"Dataset file "
                      "format\"). Labels are class indices of each node's type, -1 for '?'.")
      .def(py::init([](const py::iterable& node_types, const py::iterable& edge_types) {
             return Dataset{pgm::CrfDataset{schema_of(node_types, edge_types), {}}, "<dataset>"};
           }),
           py::arg("node_types"), py::arg("edge_types") = py::list(),
           "An empty dataset of the given schema, to fill with add_graph: node types as dicts {name, classes, "
           "features} (features: the names of the feature columns), edge types as dicts {name, first, second, "
           "features} (first and second: the endpoint node types, by name or index).")
      .def("add_graph", &add_graph, py::arg("node_types"), py::arg("node_features") = py::none(),
           py::arg("edges") = py::none(), py::arg("edge_types") = py::none(), py::arg("edge_features") = py::none(),
           py::arg("labels") = py::none(), py::arg("group") = "default", py::arg("confidences") = py::none(),
           "Appends a labelled graph and returns its index. node_types: the type index of each node (length n); "
           "node_features: n rows (a 2-D array, or one 1-D array per node when types differ in width), each as "
           "long as its type's features; edges: (m, 2) node indices; edge_types: m type indices (optional with "
           "one edge type); edge_features: m rows; labels: n class indices, -1 for none (default: all -1); "
           "group: the word leave-one-group-out splits by; confidences: None or n rows of K non-negative "
           "values (an empty row: none for that node). Checked as the dataset reader checks a file.")
      .def_property_readonly("num_graphs", [](const Dataset& d) { return d.data.graphs.size(); })
      .def("__len__", [](const Dataset& d) { return d.data.graphs.size(); })
      .def_property_readonly("source", [](const Dataset& d) { return d.source; })
      .def_property_readonly(
          "node_counts",
          [](const Dataset& d) {
            std::vector<std::size_t> n;
            for (const auto& g : d.data.graphs) n.push_back(g.graph.nodes.size());
            return int_array(n);
          },
          "Nodes of each graph (numpy int64).")
      .def_property_readonly(
          "edge_counts",
          [](const Dataset& d) {
            std::vector<std::size_t> n;
            for (const auto& g : d.data.graphs) n.push_back(g.graph.edges.size());
            return int_array(n);
          },
          "Edges of each graph (numpy int64).")
      .def_property_readonly(
          "labels",
          [](const Dataset& d) {
            py::list out;
            for (const auto& g : d.data.graphs) out.append(int_array(g.labels));
            return out;
          },
          "One numpy int64 array per graph: the class index of each node (-1: '?').")
      .def_property_readonly(
          "node_types_of",
          [](const Dataset& d) {
            py::list out;
            for (const auto& g : d.data.graphs) {
              std::vector<int> t;
              for (const auto& n : g.graph.nodes) t.push_back(n.type);
              out.append(int_array(t));
            }
            return out;
          },
          "One numpy int64 array per graph: the node type index of each node.")
      .def_property_readonly("groups",
                             [](const Dataset& d) {
                               std::vector<std::string> out;
                               for (const auto& g : d.data.graphs) out.push_back(g.group);
                               return out;
                             })
      .def_property_readonly("node_types",
                             [](const Dataset& d) { return node_types_of(d.data.schema.node_types, false); })
      .def_property_readonly(
          "edge_types",
          [](const Dataset& d) { return edge_types_of(d.data.schema.edge_types, d.data.schema.node_types, false); })
      .def(
          "save", [](const Dataset& d, const std::filesystem::path& path) { pgm::write_crf_dataset(path, d.data); },
          py::arg("path"), "Writes the dataset file.")
      .def("__repr__", [](const Dataset& d) {
        return "<pgm.Dataset " + d.source + ": " + std::to_string(d.data.graphs.size()) + " graphs>";
      });

  py::class_<Prediction>(m, "Prediction", "What CrfModel.predict returns.")
      .def_readonly("method", &Prediction::method)
      .def_readonly("marginals_method", &Prediction::marginals_method, "None without marginals")
      .def_readonly("labels", &Prediction::labels, "One numpy int64 array per graph: the MAP class index of each node")
      .def_readonly("marginals", &Prediction::marginals,
                    "None, or one numpy array per graph of shape (nodes, K): row i is node i's marginal over its "
                    "type's classes (K the most classes of a node type; NaN past a node type's own)")
      .def_readonly("energies", &Prediction::energies, "Energy (minus the log-score) of each graph's labels")
      .def_readonly("class_names", &Prediction::class_names, "One list per graph: the MAP class name of each node")
      .def_readonly("dropped_edges", &Prediction::dropped_edges, "Edges of types the model does not have, ignored")
      .def("__repr__", [](const Prediction& p) {
        return "<pgm.Prediction " + p.method + ", " + std::to_string(p.labels.size()) + " graphs>";
      });

  py::class_<Model>(m, "CrfModel", "A CRF (docs/pgm/crf.md): from pgm.train or pgm.load_model.")
      .def_static("load", &load_model, py::arg("path"), "Reads a model file written by save() or `pgm train`.")
      .def(
          "save",
          [](const Model& self, const std::filesystem::path& path) {
            pgm::write_crf_model(path, self.model, self.training);
          },
          py::arg("path"), "Writes the model file (docs/pgm/crf.md, \"Model file format\"), as `pgm train` does.")
      .def("predict", &predict, py::arg("dataset"), py::arg("method") = "icm", py::arg("marginals") = py::none(),
           py::arg("param") = py::none(),
           "MAP classes of every node of every graph by `method` and, with a marginal method (`marginals`; "
           "by default `method` when it computes marginals, 'none' for none), the marginals. Keyword "
           "arguments are method options given to every method run (--param KEY=VALUE); `param` takes "
           "--param specs, KEY=VALUE or METHOD:KEY=VALUE.")
      .def("evaluate", &evaluate, py::arg("dataset"), py::arg("methods") = py::none(), py::arg("param") = py::none(),
           "MAP accuracy of each method (a name, a comma-separated list or a list; default icm) on the labelled "
           "nodes of `dataset`, as `pgm evaluate` scores it: a list of MethodScores. Keyword arguments are "
           "method options (--param KEY=VALUE); `param` takes --param specs.")
      .def(
          "factor_graph",
          [](const Model& self, const Dataset& ds, std::size_t index) {
            if (index >= ds.data.graphs.size())
              throw py::index_error("graph " + std::to_string(index) + " does not exist");
            std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds.data, self.model);
            return pgm::instantiate(self.model, graphs[index].graph);
          },
          py::arg("dataset"), py::arg("index"),
          "The factor graph of graph `index` of `dataset` under the model (variable i is node i), for "
          "pgm.infer.")
      .def_property_readonly("num_parameters", [](const Model& self) { return self.model.num_parameters(); })
      .def_property_readonly("num_node_parameters", [](const Model& self) { return self.model.num_node_parameters(); })
      .def_property_readonly("num_edge_parameters", [](const Model& self) { return self.model.num_edge_parameters(); })
      .def_property_readonly(
          "parameters",
          [](const Model& self) {
            const auto w = self.model.parameters();
            py::array_t<double> out(static_cast<py::ssize_t>(w.size()));
            std::copy(w.begin(), w.end(), out.mutable_data());
            return out;
          },
          "A copy of every free weight (docs/pgm/crf.md, \"Flat weight vector\").")
      .def_property_readonly("node_types",
                             [](const Model& self) { return node_types_of(self.model.node_types(), true); })
      .def_property_readonly(
          "edge_types",
          [](const Model& self) { return edge_types_of(self.model.edge_types(), self.model.node_types(), true); })
      .def_property_readonly(
          "training",
          [](const Model& self) -> py::object {
            if (!self.training) return py::none();
            return training_dict(*self.training);
          },
          "The training summary (as in the model file), or None.")
      .def_readonly("variant", &Model::variant, "The tie variant training chose ('' for a loaded model)")
      .def("__eq__", [](const Model& a, const Model& b) { return a.model == b.model; })
      .def("__repr__", [](const Model& self) {
        return "<pgm.CrfModel with " + std::to_string(self.model.num_parameters()) + " weights>";
      });

  py::class_<Scores>(m, "MethodScores", "MAP accuracy of one method over a set of graphs.")
      .def_readonly("method", &Scores::method)
      .def_readonly("graphs", &Scores::graphs)
      .def_readonly("correct", &Scores::correct)
      .def_readonly("total", &Scores::total, "labelled nodes scored")
      .def_readonly("accuracy", &Scores::accuracy)
      .def_readonly("macro_f1", &Scores::macro_f1)
      .def_readonly("mean_energy", &Scores::mean_energy)
      .def_readonly("seconds_per_graph", &Scores::seconds_per_graph)
      .def("__repr__", [](const Scores& s) {
        return "<pgm.MethodScores " + s.method + ": " + std::to_string(s.correct) + " / " + std::to_string(s.total) +
               ">";
      });

  py::class_<FoldResult>(m, "FoldResult", "One fold of pgm.crossval; accuracy, correct, total of the first method.")
      .def_readonly("number", &FoldResult::number)
      .def_readonly("test_group", &FoldResult::test_group)
      .def_readonly("train_graphs", &FoldResult::train_graphs, "indices into the dataset")
      .def_readonly("test_graphs", &FoldResult::test_graphs)
      .def_readonly("train_seconds", &FoldResult::train_seconds)
      .def_property_readonly("l2_node", [](const FoldResult& f) { return strength_object(f.l2_node); })
      .def_property_readonly(
          "l2_edge", [](const FoldResult& f) { return strength_object(f.l2_edge); },
          "the chosen edge strength, 'no edges' for the local model")
      .def_readonly("variant", &FoldResult::variant)
      .def_readonly("methods", &FoldResult::methods)
      .def_readonly("accuracy", &FoldResult::accuracy)
      .def_readonly("correct", &FoldResult::correct)
      .def_readonly("total", &FoldResult::total);

  py::class_<CrossvalResult>(m, "CrossvalResult",
                             "What pgm.crossval returns; accuracy, correct, total over all folds of the first "
                             "method, `methods` per method.")
      .def_readonly("scheme", &CrossvalResult::scheme)
      .def_readonly("graphs", &CrossvalResult::graphs)
      .def_readonly("weights", &CrossvalResult::weights)
      .def_readonly("folds", &CrossvalResult::folds)
      .def_readonly("methods", &CrossvalResult::methods)
      .def_readonly("accuracy", &CrossvalResult::accuracy)
      .def_readonly("correct", &CrossvalResult::correct)
      .def_readonly("total", &CrossvalResult::total)
      .def_readonly("mean_train_seconds", &CrossvalResult::mean_train_seconds)
      .def("__repr__", [](const CrossvalResult& r) {
        return "<pgm.CrossvalResult " + std::to_string(r.folds.size()) + " folds, " + std::to_string(r.correct) +
               " / " + std::to_string(r.total) + ">";
      });

  m.def(
      "read_dataset",
      [](const std::filesystem::path& path) {
        return Dataset{pgm::read_crf_dataset(path), path.string()};
      },
      py::arg("path"), "Reads a pgm-crf-dataset file.");
  m.def(
      "parse_dataset",
      [](const std::string& text, const std::string& source) {
        return Dataset{pgm::parse_crf_dataset(text, source), source};
      },
      py::arg("text"), py::arg("source") = "<dataset>", "Parses dataset text; `source` names it in errors.");
  m.def("evaluate", &evaluate, py::arg("model"), py::arg("dataset"), py::arg("methods") = py::none(),
        py::arg("param") = py::none(), "The same as model.evaluate(dataset, ...): `pgm evaluate` from Python.");
  m.def("load_model", &load_model, py::arg("path"), "Reads a model file (the same as CrfModel.load).");
  m.def("train", &train, py::arg("dataset"),
        "Trains a CRF on `dataset` as `pgm train` does, its options by keyword with the flags' names "
        "(dashes as underscores; --ties is ties, --tie is tie). Progress lines on stderr unless quiet "
        "(default True).");
  m.def("crossval", &crossval, py::arg("dataset"), py::arg("folds") = 0, py::arg("methods") = py::none(),
        py::arg("param") = py::none(),
        "Cross-validation as `pgm crossval` does: folds 0 leaves one group out, K deals the groups into K "
        "folds; `methods` a name, a comma-separated list or a list of names (default icm); `param` "
        "--param specs; training options by keyword as pgm.train takes them.");
}
