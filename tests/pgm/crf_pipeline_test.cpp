// The CRF pipeline of pgm/crf_pipeline.hpp (what pgm train, predict and
// crossval and the Python module run): model building from a schema, the
// options' checks, training with given strengths against the trainer called
// by hand, prediction and cross-validation.
#include "pgm/crf_pipeline.hpp"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pgm/crf_graph.hpp"
#include "pgm/evaluation.hpp"

namespace pgm {
namespace {

// Two node types with different class counts, an edge type within one and
// one across them; three groups of two graphs.
const char* const kDataset = R"(pgm-crf-dataset 1
node_type object classes mug plate spoon features size flatness
node_type surface classes table shelf features height
edge_type near object object features distance
edge_type on object surface features gap

graph kitchen
node object mug 1.9 0.9 confidence 0.7 0.2 0.1
node object spoon -0.4 -1.3 confidence 0.1 0.1 0.8
node surface table 0.1
edge 0 1 near 0.15
edge 0 2 on 0.02
edge 1 2 on 0.4
graph kitchen
node object plate -0.1 0.8
node object spoon 0.2 -0.7 confidence 0.1 0.2 0.7
node surface shelf 1.1
edge 1 0 near 0.9
edge 1 2 on 0.1
graph office
node object mug 0.5 0.0 confidence 0.6 0.2 0.2
node object mug 0.0 0.5 confidence 0.7 0.2 0.1
node surface table -0.2
edge 0 1 near 0.6
edge 0 2 on 0.3
graph office
node object spoon -0.3 -1.4 confidence 0.2 0.1 0.7
node object plate -0.4 0.8 confidence 0.1 0.7 0.2
node surface shelf 0.9
edge 0 1 near 0.7
edge 1 2 on 0.05
graph lab
node object mug 1.0 -0.5 confidence 0.6 0.1 0.3
node object spoon -1.0 -0.5
node surface table 0.0
edge 0 1 near 0.7
edge 0 2 on 0.2
graph lab
node object plate 1.2 0.6 confidence 0.1 0.7 0.2
node object plate -0.5 0.3 confidence 0.1 0.6 0.3
node surface shelf 1.3
edge 0 1 near 0.9
edge 0 2 on 0.6
)";

CrfDataset dataset() { return parse_crf_dataset(kDataset, "test.crfd"); }

TEST(CrfPipeline, DefaultModelHasBiasesPottsTiesAndFullTiesAcrossClassCounts) {
  const CrfDataset ds = dataset();
  const CrfModel m = build_crf_model(ds.schema, CrfTrainOptions{});
  for (const NodeType& nt : m.node_types()) {
    EXPECT_TRUE(nt.bias);
    EXPECT_EQ(nt.unary_mode, UnaryMode::kConfidenceScaled);
  }
  const EdgeType& near = m.edge_type(m.find_edge_type("near"));
  const EdgeType& on = m.edge_type(m.find_edge_type("on"));
  ASSERT_EQ(near.ties.size(), 2u);  // distance, bias
  EXPECT_EQ(near.tie(0).kind, TieKind::kPotts);
  EXPECT_EQ(near.tie(1).kind, TieKind::kSymmetric);
  // object (3 classes) to surface (2): ties that need equal class counts fall back to full.
  EXPECT_EQ(on.tie(0).kind, TieKind::kFull);
  EXPECT_EQ(on.tie(1).kind, TieKind::kFull);
  // 3 x 3 + 2 x 2 node weights; near: 1 Potts + 6 symmetric; on: 2 full 3 x 2 matrices.
  EXPECT_EQ(m.num_node_parameters(), 9 + 4);
  EXPECT_EQ(m.num_edge_parameters(), 1 + 6 + 12);
}

TEST(CrfPipeline, TieSpecsAndTheirErrors) {
  const CrfDataset ds = dataset();
  CrfTrainOptions o;
  o.edge_bias = false;
  o.ties = {"distance=diagonal"};
  const CrfModel m = build_crf_model(ds.schema, o);
  EXPECT_EQ(m.edge_type(m.find_edge_type("near")).tie(0).kind, TieKind::kDiagonal);
  o.ties = {"nosuch=full"};
  EXPECT_THROW(build_crf_model(ds.schema, o), std::invalid_argument);
  o.ties = {"distance"};
  EXPECT_THROW(build_crf_model(ds.schema, o), std::invalid_argument);
  o.ties = {};
  o.default_tie = "transpose";
  EXPECT_THROW(build_crf_model(ds.schema, o), std::invalid_argument);
  o.default_tie = "potts";
  o.unary_only = true;
  EXPECT_EQ(build_crf_model(ds.schema, o).num_edge_types(), 0);
}

TEST(CrfPipeline, OptionsValidateWhatTheFlagsCheck) {
  const auto bad = [](auto change) {
    CrfTrainOptions o;
    change(o);
    EXPECT_THROW(o.validate(), OptionsError);
  };
  bad([](CrfTrainOptions& o) { o.l2 = -1.0; });
  bad([](CrfTrainOptions& o) { o.l2_node = "sometimes"; });
  bad([](CrfTrainOptions& o) { o.l2_edge = "1e-3x"; });
  bad([](CrfTrainOptions& o) { o.inner_folds = 1; });
  bad([](CrfTrainOptions& o) { o.select_rule = "median"; });
  bad([](CrfTrainOptions& o) { o.grid_l2_edge = {0.1, -2.0}; });
  bad([](CrfTrainOptions& o) { o.max_clique_states = 0; });
  bad([](CrfTrainOptions& o) { o.unary_mode = "automatic"; });
  try {
    check_unary_mode_choice("scaled");
    ADD_FAILURE() << "'scaled' was accepted";
  } catch (const OptionsError& e) {
    EXPECT_STREQ(e.what(),
                 "unknown unary mode 'scaled' (expected auto, linear, confidence_scaled, confidence_prior, "
                 "confidence_features)");
  }
  CrfTrainOptions fine;
  fine.l2_node = "0.5";
  EXPECT_NO_THROW(fine.validate());
  EXPECT_TRUE(selects_strengths(fine));  // l2_edge is still auto
  fine.l2 = 0.1;
  EXPECT_FALSE(selects_strengths(fine));
}

TEST(CrfPipeline, TrainingWithGivenStrengthsIsTheTrainerCalledByHand) {
  const CrfDataset ds = dataset();
  CrfTrainOptions o;
  o.unary_mode = "confidence_scaled";
  o.l2 = 0.05;
  o.threads = 1;
  const SelectedModel fitted = train_crf(ds, o, "test.crfd");
  CrfModel by_hand = build_crf_model(ds.schema, o);
  const std::vector<LabelledCrfGraph> graphs = to_model_types(ds, by_hand);
  ObjectiveOptions po;
  po.l2_node = po.l2_edge = 0.05;
  po.num_threads = 1;
  const TrainingSummary s = train(by_hand, graphs, po, TrainerOptions{}, true);
  EXPECT_EQ(fitted.model, by_hand);
  EXPECT_EQ(fitted.training.final_objective, s.final_objective);
  EXPECT_FALSE(fitted.training.selection);
  CrfDataset empty = ds;
  empty.graphs.clear();
  EXPECT_THROW(train_crf(empty, o, "empty.crfd"), std::invalid_argument);
}

TEST(CrfPipeline, TheDefaultsChooseTheUnaryModeAndTheStrengths) {
  const CrfTrainOptions o;
  EXPECT_EQ(o.unary_mode, kDefaultUnaryMode);
  EXPECT_EQ(o.unary_mode, "auto");
  EXPECT_TRUE(selects_strengths(o));
  EXPECT_TRUE(selects_unary_mode(o));
}

TEST(CrfPipeline, AutoStrengthsCarryTheirSelection) {
  CrfTrainOptions o;
  o.threads = 1;
  const SelectedModel fitted = train_crf(dataset(), o, "test.crfd");
  ASSERT_TRUE(fitted.training.selection);
  EXPECT_EQ(fitted.training.selection->solver, "icm");
  EXPECT_EQ(fitted.training.selection->scheme, "leave-one-group-out");
}

TEST(CrfPipeline, AutoUnaryModeSelectsAmongTheTwoConfidenceModes) {
  CrfTrainOptions o;
  o.threads = 1;
  o.unary_mode = "auto";
  EXPECT_TRUE(selects_unary_mode(o));
  EXPECT_EQ(crf_unary_modes(o), (std::vector<std::string>{"confidence_scaled", "confidence_features"}));
  // With the strengths given, the selection is over the modes alone.
  o.l2 = 0.05;
  const SelectedModel fitted = train_crf(dataset(), o, "test.crfd");
  ASSERT_TRUE(fitted.training.selection);
  const SelectionResult& sel = *fitted.training.selection;
  std::vector<std::string> names;
  for (const SelectionCandidate& c : sel.candidates) names.push_back(c.variant);
  EXPECT_EQ(names,
            (std::vector<std::string>{"confidence_scaled:potts/symmetric", "confidence_features:potts/symmetric",
                                      "confidence_scaled:potts/symmetric", "confidence_features:potts/symmetric"}));
  for (const SelectionCandidate& c : sel.candidates) EXPECT_EQ(c.l2_node, 0.05);
  EXPECT_EQ(sel.candidates[2].l2_edge, 0.05);
  ASSERT_NE(sel.best(), nullptr);
  EXPECT_NE(sel.best()->l2_edge, kNoEdges) << "a given l2_edge keeps the edges";
  EXPECT_EQ(fitted.variant, sel.best()->variant);
  const UnaryMode chosen = fitted.variant.rfind("confidence_features", 0) == 0 ? UnaryMode::kConfidenceFeatures
                                                                               : UnaryMode::kConfidenceScaled;
  for (int t = 0; t < fitted.model.num_node_types(); ++t) EXPECT_EQ(fitted.model.node_type(t).unary_mode, chosen);
  // One mode named: no selection.
  o.unary_mode = "confidence_features";
  EXPECT_FALSE(selects_unary_mode(o));
  EXPECT_FALSE(train_crf(dataset(), o, "test.crfd").training.selection);
}

// Without confidences every unary mode scores w_l . f: confidence_scaled and
// confidence_features train the same energies (checked on every assignment
// of every graph), so `auto` trains the first mode only, under its name; one
// node with confidences brings the comparison back.
TEST(CrfPipeline, WithoutConfidencesTheUnaryModesAgreeAndAutoTrainsOnlyTheFirst) {
  CrfDataset ds = dataset();
  for (LabelledCrfGraph& g : ds.graphs)
    for (CrfNode& n : g.graph.nodes) n.confidence.clear();
  CrfTrainOptions o;
  o.threads = 1;
  o.l2 = 0.05;
  o.unary_mode = "confidence_scaled";
  const CrfModel scaled = train_crf(ds, o, "test.crfd").model;
  o.unary_mode = "confidence_features";
  const CrfModel features = train_crf(ds, o, "test.crfd").model;
  int assignments = 0;
  for (const LabelledCrfGraph& g : crf_training_set(ds, o).graphs) {
    const FactorGraph a = instantiate(scaled, g.graph);
    const FactorGraph b = instantiate(features, g.graph);
    Assignment x(static_cast<std::size_t>(a.num_variables()), 0);
    for (;;) {
      EXPECT_NEAR(a.energy(x), b.energy(x), 1e-9);
      ++assignments;
      int v = 0;
      while (v < a.num_variables() && ++x[static_cast<std::size_t>(v)] == a.cardinality(v))
        x[static_cast<std::size_t>(v++)] = 0;
      if (v == a.num_variables()) break;
    }
  }
  EXPECT_EQ(assignments, 6 * 3 * 3 * 2);

  o.unary_mode = "auto";
  const SelectedModel fitted = train_crf(ds, o, "test.crfd");
  ASSERT_TRUE(fitted.training.selection);
  std::vector<std::string> names;
  for (const SelectionCandidate& c : fitted.training.selection->candidates) names.push_back(c.variant);
  // The local candidate of a single node-type variant is unnamed, "(local)".
  EXPECT_EQ(names, (std::vector<std::string>{"", "confidence_scaled:potts/symmetric"}));
  EXPECT_EQ(fitted.variant, "confidence_scaled:potts/symmetric");
  const auto p = fitted.model.parameters();
  const auto q = scaled.parameters();
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], q[i], 1e-9) << "weight " << i;

  ds.graphs[0].graph.nodes[0].confidence = {0.7, 0.2, 0.1};
  EXPECT_EQ(train_crf(ds, o, "test.crfd").training.selection->candidates.size(), 4u);
  const std::vector<UnaryMode> both{UnaryMode::kConfidenceScaled, UnaryMode::kConfidenceFeatures};
  EXPECT_EQ(unary_modes_to_compare(both, ds.graphs), both);
  EXPECT_EQ(unary_modes_to_compare(both, std::span<const LabelledCrfGraph>(ds.graphs).subspan(1)),
            std::vector<UnaryMode>{UnaryMode::kConfidenceScaled});
  EXPECT_TRUE(unary_modes_to_compare({}, ds.graphs).empty());
}

TEST(CrfPipeline, PredictorPicksMarginalsAsThePredictCommand) {
  EXPECT_EQ(CrfPredictor(CrfPredictOptions{"junction-tree", "", {}}).marginals_method(), "junction-tree");
  EXPECT_EQ(CrfPredictor(CrfPredictOptions{"icm", "", {}}).marginals_method(), "");
  EXPECT_EQ(CrfPredictor(CrfPredictOptions{"junction-tree", "none", {}}).marginals_method(), "");
  EXPECT_EQ(CrfPredictor(CrfPredictOptions{"icm", "lbp", {"lbp:damping=0.5"}}).marginals_method(), "lbp");
  EXPECT_THROW(CrfPredictor(CrfPredictOptions{"icm", "", {"trw-s:max_iter=5"}}), std::invalid_argument);
  EXPECT_THROW(CrfPredictor(CrfPredictOptions{"icm", "", {"damping=0.5"}}), OptionsError);
  EXPECT_THROW(CrfPredictor(CrfPredictOptions{"nope", "", {}}), OptionsError);
}

TEST(CrfPipeline, PredictionIsTheSolversMapAndNormalisedMarginals) {
  const CrfDataset ds = dataset();
  CrfTrainOptions o;
  o.l2 = 0.05;
  o.threads = 1;
  const CrfModel model = train_crf(ds, o, "test.crfd").model;
  const CrfPrediction p = CrfPredictor(CrfPredictOptions{"junction-tree", "", {}}).predict(model, ds, "test.crfd");
  ASSERT_EQ(p.predictions.size(), ds.graphs.size());
  const auto solver = make_map_solver(Method::kBruteForce);
  const std::vector<Assignment> best = pgm::predict(model, p.graphs, *solver);
  for (std::size_t g = 0; g < p.graphs.size(); ++g) {
    EXPECT_EQ(p.predictions[g].labels, best[g]);
    const FactorGraph fg = instantiate(model, p.graphs[g].graph);
    EXPECT_DOUBLE_EQ(p.predictions[g].energy, fg.energy(best[g]));
    ASSERT_EQ(p.predictions[g].marginals.size(), p.graphs[g].graph.nodes.size());
    for (const Eigen::ArrayXd& m : p.predictions[g].marginals) EXPECT_NEAR(m.sum(), 1.0, 1e-12);
    EXPECT_EQ(p.predictions[g].marginals.back().size(), 2);  // the surface
  }
}

// The predictor keeps one workspace per solver across the graphs of a run:
// its predictions are exactly those of each graph solved on its own, for
// graphs of the same structure one after another (one structure kept) and of
// other structures in between.
TEST(CrfPipeline, PredictionWithWorkspacesIsThatOfSolvesWithoutThem) {
  const CrfDataset ds = dataset();
  CrfTrainOptions o;
  o.l2 = 0.05;
  o.threads = 1;
  const CrfModel model = train_crf(ds, o, "test.crfd").model;
  const std::vector<LabelledCrfGraph> base = to_model_types(ds, model);
  std::vector<LabelledCrfGraph> graphs;
  for (const LabelledCrfGraph& g : base) graphs.insert(graphs.end(), 2, g);
  graphs.insert(graphs.end(), base.rbegin(), base.rend());
  for (const auto& [map, marginals] : {std::pair<Method, Method>{Method::kJunctionTree, Method::kJunctionTree},
                                       {Method::kBruteForce, Method::kBruteForce},
                                       {Method::kJunctionTree, Method::kBruteForce},
                                       {Method::kIcm, Method::kLoopyBp}}) {
    SCOPED_TRACE(to_string(map) + " / " + to_string(marginals));
    const CrfPredictor predictor(CrfPredictOptions{to_string(map), to_string(marginals), {}});
    const std::vector<CrfGraphPrediction> p = predictor.predict(model, graphs, "test.crfd");
    ASSERT_EQ(p.size(), graphs.size());
    const auto map_solver = make_map_solver(map);
    const auto marginal_solver = make_marginal_solver(marginals);
    for (std::size_t g = 0; g < graphs.size(); ++g) {
      SCOPED_TRACE("graph " + std::to_string(g));
      const FactorGraph fg = instantiate(model, graphs[g].graph);
      const MapResult alone = map_solver->solve(fg);
      EXPECT_EQ(p[g].energy, fg.energy(alone.assignment));
      Assignment labels = alone.assignment;
      labels.resize(graphs[g].graph.nodes.size());
      EXPECT_EQ(p[g].labels, labels);
      const MarginalResult beliefs = marginal_solver->solve(fg);
      ASSERT_EQ(p[g].marginals.size(), graphs[g].graph.nodes.size());
      ASSERT_LE(p[g].marginals.size(), beliefs.variable_beliefs.size());
      for (std::size_t v = 0; v < p[g].marginals.size(); ++v) {
        EXPECT_TRUE((p[g].marginals[v] == beliefs.variable_beliefs[v]).all()) << "node " << v;
      }
    }
  }
}

TEST(CrfPipeline, CrossvalFoldsSumToTheTotalAndFollowTheScheme) {
  const CrfDataset ds = dataset();
  CrfTrainOptions o;
  o.threads = 1;
  std::vector<NamedMapSolver> solvers;
  solvers.push_back({"junction-tree", make_map_solver(Method::kJunctionTree)});
  solvers.push_back({"icm", make_map_solver(Method::kIcm)});
  int started = 0;
  int folds_seen = 0;
  CrfCrossvalHooks hooks;
  hooks.on_start = [&](const CrfCrossvalPlan& plan) {
    ++started;
    EXPECT_EQ(plan.folds, 3u);
    EXPECT_EQ(plan.graphs, 6u);
  };
  hooks.on_fold = [&](const CrfFoldOutcome& f) { EXPECT_EQ(f.number, ++folds_seen); };
  const CrfCrossvalResult r = crossval_crf(ds, o, solvers, "test.crfd", 0, hooks);
  EXPECT_EQ(started, 1);
  EXPECT_EQ(folds_seen, 3);
  EXPECT_EQ(r.plan.scheme, "leave-one-group-out");
  ASSERT_EQ(r.folds.size(), 3u);
  EXPECT_EQ(r.folds[1].fold.test_group, "office");
  int correct = 0;
  int total = 0;
  for (const CrfFoldOutcome& f : r.folds) {
    correct += f.scores.front().correct;
    total += f.scores.front().total;
    // The selection is scored by the first method when select_by is empty
    // (SelectionResult::solver holds the solver's name()).
    ASSERT_TRUE(f.training.selection);
    EXPECT_EQ(f.training.selection->solver, "junction_tree");  // the solver's own name
  }
  EXPECT_EQ(r.total.front().correct, correct);
  EXPECT_EQ(r.total.front().total, total);
  EXPECT_EQ(total, 18);
  EXPECT_EQ(r.total.size(), 2u);

  const CrfCrossvalResult two = crossval_crf(ds, o, solvers, "test.crfd", 2);
  EXPECT_EQ(two.folds.size(), 2u);
  EXPECT_EQ(two.plan.scheme, "groups in 2 folds");
  EXPECT_THROW(crossval_crf(ds, o, solvers, "test.crfd", 1), OptionsError);

  CrfDataset one = ds;
  for (LabelledCrfGraph& g : one.graphs) g.group = "only";
  try {
    crossval_crf(one, o, solvers, "one.crfd");
    ADD_FAILURE() << "one group cross-validated";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "one.crfd: cross-validation needs at least two groups, found 1");
  }
}

}  // namespace
}  // namespace pgm
