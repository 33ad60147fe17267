#include "pgm/training_objective.hpp"

#include <array>
#include <cmath>
#include <string>

#include "detail/graph_objective.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/pseudo_likelihood.hpp"

namespace pgm {

namespace {

constexpr std::array kKinds{ObjectiveKind::kPseudoLikelihood, ObjectiveKind::kLikelihood, ObjectiveKind::kBethe,
                            ObjectiveKind::kTrw, ObjectiveKind::kMaxMargin};

constexpr EnumName<ObjectiveKind> kKindNames[] = {{ObjectiveKind::kPseudoLikelihood, "pseudo-likelihood"},
                                                  {ObjectiveKind::kLikelihood, "likelihood"},
                                                  {ObjectiveKind::kBethe, "bethe"},
                                                  {ObjectiveKind::kTrw, "trw"},
                                                  {ObjectiveKind::kMaxMargin, "max-margin"}};

}  // namespace

std::string to_string(ObjectiveKind k) { return std::string(name_of(kKindNames, k)); }

ObjectiveKind parse_objective_kind(std::string_view name) {
  return parse_name<OptionsError>(kKindNames, name, "training objective");
}

std::span<const ObjectiveKind> objective_kinds() { return kKinds; }

void ObjectiveOptions::validate() const {
  if (!(l2_node >= 0.0 && std::isfinite(l2_node)))
    throw OptionsError("ObjectiveOptions.l2_node must be finite and >= 0");
  if (!(l2_edge >= 0.0 && std::isfinite(l2_edge)))
    throw OptionsError("ObjectiveOptions.l2_edge must be finite and >= 0");
  if (num_threads < 0) throw OptionsError("ObjectiveOptions.num_threads must be >= 0");
  if (bp_max_iterations < 1) throw OptionsError("ObjectiveOptions.bp_max_iterations must be >= 1");
  if (!(bp_tolerance > 0.0 && std::isfinite(bp_tolerance)))
    throw OptionsError("ObjectiveOptions.bp_tolerance must be finite and > 0");
  if (!(bp_damping >= 0.0 && bp_damping < 1.0)) throw OptionsError("ObjectiveOptions.bp_damping must be in [0, 1)");
  if (bp_clamped_variables < 0 || bp_clamped_variables > 16)
    throw OptionsError("ObjectiveOptions.bp_clamped_variables must be in [0, 16]");
  if (max_clique_states < 1) throw OptionsError("ObjectiveOptions.max_clique_states must be >= 1");
  if (loss_augmented_method.empty())
    throw OptionsError("ObjectiveOptions.loss_augmented_method must name a MAP method (e.g. junction-tree)");
  for (std::size_t t = 0; t < class_weights.size(); ++t)
    for (double c : class_weights[t])
      if (!(c > 0.0 && std::isfinite(c)))
        throw OptionsError("ObjectiveOptions.class_weights[" + std::to_string(t) + "] must be finite and positive");
}

std::vector<std::vector<double>> inverse_frequency_class_weights(const CrfModel& model,
                                                                 std::span<const LabelledCrfGraph> graphs) {
  std::vector<std::vector<double>> count(static_cast<std::size_t>(model.num_node_types()));
  for (int t = 0; t < model.num_node_types(); ++t)
    count[static_cast<std::size_t>(t)].assign(static_cast<std::size_t>(model.node_type(t).num_classes()), 0.0);
  for (const LabelledCrfGraph& g : graphs)
    for (std::size_t i = 0; i < g.graph.nodes.size(); ++i) {
      const int t = g.graph.nodes[i].type;
      if (t < 0 || t >= model.num_node_types()) continue;
      const int y = g.labels[i];
      if (y >= 0 && y < model.node_type(t).num_classes())
        count[static_cast<std::size_t>(t)][static_cast<std::size_t>(y)] += 1.0;
    }
  for (auto& c : count) {
    double total = 0.0;
    for (double x : c) total += x;
    const double k = static_cast<double>(c.size());
    for (double& x : c) x = x > 0.0 ? total / (k * x) : 1.0;
  }
  return count;
}

std::unique_ptr<TrainingObjective> make_objective(const CrfModel& model, std::span<const LabelledCrfGraph> graphs,
                                                  const ObjectiveOptions& options) {
  options.validate();
  switch (options.kind) {
    case ObjectiveKind::kPseudoLikelihood: return std::make_unique<PseudoLikelihood>(model, graphs, options);
    case ObjectiveKind::kLikelihood: return detail::make_likelihood(model, graphs, options);
    case ObjectiveKind::kBethe: return detail::make_bethe_likelihood(model, graphs, options);
    case ObjectiveKind::kTrw: return detail::make_trw_likelihood(model, graphs, options);
    case ObjectiveKind::kMaxMargin: return detail::make_max_margin(model, graphs, options);
  }
  throw OptionsError("training objective enum value " + std::to_string(static_cast<int>(options.kind)) +
                     " is not known");
}

}  // namespace pgm
