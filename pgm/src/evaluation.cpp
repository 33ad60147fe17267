#include "pgm/evaluation.hpp"

#include <unordered_map>

#include "pgm/crf_graph.hpp"
#include "pgm/run_monitor.hpp"

namespace pgm {

ClassificationReport::ClassificationReport(std::vector<std::string> class_names) : classes(std::move(class_names)) {
  const auto k = static_cast<Eigen::Index>(classes.size());
  confusion = Eigen::MatrixXi::Zero(k, k);
  support.assign(classes.size(), 0);
  precision.assign(classes.size(), 0.0);
  recall.assign(classes.size(), 0.0);
  f1.assign(classes.size(), 0.0);
}

void ClassificationReport::add(int truth, int predicted) {
  const int k = static_cast<int>(classes.size());
  if (truth < 0 || truth >= k || predicted < 0 || predicted >= k)
    throw ModelError("classification report: label out of range [0, " + std::to_string(k) + ")");
  ++confusion(truth, predicted);
}

void ClassificationReport::merge(const ClassificationReport& other) {
  if (other.classes != classes) throw ModelError("classification report: merging reports of different classes");
  confusion += other.confusion;
}

void ClassificationReport::finish() {
  const auto k = confusion.rows();
  total = confusion.sum();
  correct = confusion.trace();
  accuracy = total > 0 ? static_cast<double>(correct) / total : 0.0;
  double f1_sum = 0.0;
  int f1_count = 0;
  for (Eigen::Index c = 0; c < k; ++c) {
    const int tp = confusion(c, c);
    const int actual = confusion.row(c).sum();
    const int predicted = confusion.col(c).sum();
    const auto u = static_cast<std::size_t>(c);
    support[u] = actual;
    precision[u] = predicted > 0 ? static_cast<double>(tp) / predicted : 0.0;
    recall[u] = actual > 0 ? static_cast<double>(tp) / actual : 0.0;
    const double s = precision[u] + recall[u];
    f1[u] = s > 0.0 ? 2.0 * precision[u] * recall[u] / s : 0.0;
    if (actual > 0 || predicted > 0) {
      f1_sum += f1[u];
      ++f1_count;
    }
  }
  macro_f1 = f1_count > 0 ? f1_sum / f1_count : 0.0;
}

std::vector<ClassificationReport> score_predictions(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                    std::span<const Assignment> predictions) {
  if (graphs.size() != predictions.size())
    throw ModelError("score_predictions: " + std::to_string(predictions.size()) + " predictions for " +
                     std::to_string(graphs.size()) + " graphs");
  std::vector<ClassificationReport> reports;
  for (const NodeType& nt : model.node_types()) reports.emplace_back(nt.classes);
  for (std::size_t g = 0; g < graphs.size(); ++g) {
    const LabelledCrfGraph& lg = graphs[g];
    if (predictions[g].size() != lg.graph.nodes.size() || lg.labels.size() != lg.graph.nodes.size())
      throw ModelError("score_predictions: graph " + std::to_string(g) +
                       " has a prediction or labels of the wrong size");
    for (std::size_t i = 0; i < lg.graph.nodes.size(); ++i)
      if (lg.labels[i] != kUnlabelled)
        reports[static_cast<std::size_t>(lg.graph.nodes[i].type)].add(lg.labels[i], predictions[g][i]);
  }
  for (auto& r : reports) r.finish();
  return reports;
}

std::vector<Assignment> predict(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                const MapSolver& solver) {
  std::vector<Assignment> out;
  out.reserve(graphs.size());
  WorkspaceSlot workspace;  // the solver's buffers, from graph to graph
  for (const LabelledCrfGraph& g : graphs)
    out.push_back(solver.solve_map_reusing(instantiate(model, g.graph), workspace).assignment);
  return out;
}

void MethodScores::merge(const MethodScores& other) {
  if (method.empty() && reports.empty() && graphs == 0) {
    method = other.method;
    node_types = other.node_types;
    for (const ClassificationReport& r : other.reports) reports.emplace_back(r.classes);
  }
  if (other.method != method) throw ModelError("method scores: merging '" + other.method + "' into '" + method + "'");
  if (other.node_types != node_types || other.reports.size() != reports.size())
    throw ModelError("method scores of '" + method + "': merging scores of different node types");
  for (std::size_t t = 0; t < reports.size(); ++t) reports[t].merge(other.reports[t]);
  graphs += other.graphs;
  energy_sum += other.energy_sum;
  seconds += other.seconds;
}

void MethodScores::finish() {
  total = 0;
  correct = 0;
  double f1_sum = 0.0;
  int f1_count = 0;
  for (ClassificationReport& r : reports) {
    r.finish();
    total += r.total;
    correct += r.correct;
    for (Eigen::Index c = 0; c < r.confusion.rows(); ++c)
      if (r.confusion.row(c).sum() > 0 || r.confusion.col(c).sum() > 0) {
        f1_sum += r.f1[static_cast<std::size_t>(c)];
        ++f1_count;
      }
  }
  accuracy = total > 0 ? static_cast<double>(correct) / total : 0.0;
  macro_f1 = f1_count > 0 ? f1_sum / f1_count : 0.0;
  mean_energy = graphs > 0 ? energy_sum / graphs : 0.0;
  seconds_per_graph = graphs > 0 ? seconds / graphs : 0.0;
}

std::vector<MethodScores> evaluate_methods(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                           std::span<const NamedMapSolver> solvers) {
  std::vector<MethodScores> out(solvers.size());
  for (std::size_t m = 0; m < solvers.size(); ++m) {
    if (!solvers[m].solver) throw ModelError("evaluate_methods: method '" + solvers[m].name + "' has no solver");
    out[m].method = solvers[m].name;
    for (const NodeType& nt : model.node_types()) {
      out[m].node_types.push_back(nt.name);
      out[m].reports.emplace_back(nt.classes);
    }
  }
  // One workspace per solver for all the graphs (MapSolver::solve_map_reusing).
  std::vector<WorkspaceSlot> workspaces(solvers.size());
  for (std::size_t k = 0; k < graphs.size(); ++k) {
    const LabelledCrfGraph& g = graphs[k];
    try {
      validate(model, g, UnlabelledNodes::kAccept);
    } catch (const ModelError& e) {
      throw ModelError("graph " + std::to_string(k) + " (group '" + g.group + "'): " + e.what());
    }
    const FactorGraph fg = instantiate(model, g.graph);
    for (std::size_t m = 0; m < solvers.size(); ++m) {
      const Stopwatch watch;
      const MapResult r = solvers[m].solver->solve_map_reusing(fg, workspaces[m]);
      const double seconds = watch.seconds();
      MethodScores& s = out[m];
      s.seconds += seconds;
      s.energy_sum += fg.energy(r.assignment);
      ++s.graphs;
      for (std::size_t i = 0; i < g.graph.nodes.size(); ++i)
        if (g.labels[i] != kUnlabelled)
          s.reports[static_cast<std::size_t>(g.graph.nodes[i].type)].add(g.labels[i], r.assignment[i]);
    }
  }
  for (MethodScores& s : out) s.finish();
  return out;
}

std::vector<Fold> leave_one_group_out(std::span<const LabelledCrfGraph> graphs) {
  std::vector<std::string> groups;
  std::unordered_map<std::string, int> index;
  std::vector<int> group_of(graphs.size());
  for (std::size_t g = 0; g < graphs.size(); ++g) {
    auto [it, inserted] = index.try_emplace(graphs[g].group, static_cast<int>(groups.size()));
    if (inserted) groups.push_back(graphs[g].group);
    group_of[g] = it->second;
  }
  std::vector<Fold> folds(groups.size());
  for (std::size_t k = 0; k < groups.size(); ++k) folds[k].test_group = groups[k];
  for (std::size_t g = 0; g < graphs.size(); ++g)
    for (std::size_t k = 0; k < groups.size(); ++k)
      (static_cast<int>(k) == group_of[g] ? folds[k].test : folds[k].train).push_back(static_cast<int>(g));
  return folds;
}

CrossValidationResult cross_validate(std::span<const LabelledCrfGraph> graphs, std::span<const Fold> folds,
                                     const TrainFunction& train, const PredictFunction& predict_fn,
                                     const FoldCallback& on_fold) {
  CrossValidationResult result;
  for (const Fold& fold : folds) {
    if (fold.train.empty() || fold.test.empty()) continue;
    std::vector<LabelledCrfGraph> train_set;
    std::vector<LabelledCrfGraph> test_set;
    train_set.reserve(fold.train.size());
    test_set.reserve(fold.test.size());
    for (int g : fold.train) train_set.push_back(graphs[static_cast<std::size_t>(g)]);
    for (int g : fold.test) test_set.push_back(graphs[static_cast<std::size_t>(g)]);
    FoldResult fr;
    fr.fold = fold;
    Stopwatch watch;
    const CrfModel model = train(train_set);
    fr.train_seconds = watch.seconds();
    watch.restart();
    const std::vector<Assignment> pred = predict_fn(model, test_set);
    fr.predict_seconds = watch.seconds();
    fr.reports = score_predictions(model, test_set, pred);
    if (result.total.empty()) {
      for (const auto& r : fr.reports) result.total.emplace_back(r.classes);
    }
    for (std::size_t t = 0; t < fr.reports.size() && t < result.total.size(); ++t) result.total[t].merge(fr.reports[t]);
    if (on_fold) on_fold(fr);
    result.folds.push_back(std::move(fr));
  }
  for (auto& r : result.total) r.finish();
  return result;
}

}  // namespace pgm
