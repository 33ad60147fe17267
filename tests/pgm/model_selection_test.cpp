#include "pgm/model_selection.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "crf_test_util.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/methods.hpp"

namespace pgm {
namespace {

using testing::small_model;

std::vector<LabelledCrfGraph> graphs_in_groups(int graphs, int groups) {
  std::vector<LabelledCrfGraph> out(static_cast<std::size_t>(graphs));
  for (int g = 0; g < graphs; ++g) out[static_cast<std::size_t>(g)].group = "s" + std::to_string(g % groups);
  return out;
}

// Every graph is tested exactly once, never trained on in its own fold, and a
// group is never split.
void expect_partition(const std::vector<LabelledCrfGraph>& graphs, const std::vector<Fold>& folds) {
  std::vector<int> tested(graphs.size(), 0);
  for (const Fold& f : folds) {
    std::set<std::string> test_groups;
    for (int i : f.test) {
      ++tested[static_cast<std::size_t>(i)];
      test_groups.insert(graphs[static_cast<std::size_t>(i)].group);
    }
    EXPECT_EQ(f.train.size() + f.test.size(), graphs.size());
    for (int i : f.train) EXPECT_EQ(std::count(f.test.begin(), f.test.end(), i), 0);
    if (graphs.front().group != graphs.back().group) {
      for (int i : f.train) EXPECT_EQ(test_groups.count(graphs[static_cast<std::size_t>(i)].group), 0u);
    }
  }
  for (int t : tested) EXPECT_EQ(t, 1);
}

TEST(InnerFolds, LeaveOneGroupOutUpToTheFoldCount) {
  const auto graphs = graphs_in_groups(12, 4);
  std::string scheme;
  const auto folds = inner_folds(graphs, 5, &scheme);
  EXPECT_EQ(folds.size(), 4u);
  EXPECT_EQ(scheme, "leave-one-group-out");
  expect_partition(graphs, folds);
}

TEST(InnerFolds, ManyGroupsAreDealtIntoKFolds) {
  const auto graphs = graphs_in_groups(30, 10);
  std::string scheme;
  const auto folds = inner_folds(graphs, 3, &scheme);
  EXPECT_EQ(folds.size(), 3u);
  EXPECT_EQ(scheme, "groups in 3 folds");
  expect_partition(graphs, folds);
}

TEST(InnerFolds, OneGroupIsSplitByGraph) {
  const auto graphs = graphs_in_groups(7, 1);
  std::string scheme;
  const auto folds = inner_folds(graphs, 5, &scheme);
  EXPECT_EQ(folds.size(), 5u);
  EXPECT_EQ(scheme, "graphs in 5 folds");
  expect_partition(graphs, folds);
  EXPECT_TRUE(inner_folds(graphs_in_groups(1, 1), 5).empty());
}

// A CRF whose context decides: weak local evidence, strong agreement of
// neighbours on edges with a large feature.
CrfModel context_truth() {
  CrfModel truth = small_model(3, 1, 1, UnaryMode::kLinear, TieKind::kFull);
  std::vector<double> w(static_cast<std::size_t>(truth.num_parameters()), 0.0);
  for (int l = 0; l < 3; ++l) w[static_cast<std::size_t>(l * 2)] = 0.4 * (l - 1);  // feature, per class
  const auto idx = truth.edge_parameter_index(0);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const std::size_t base = (static_cast<std::size_t>(a) + 3u * static_cast<std::size_t>(b)) * 2u;
      w[static_cast<std::size_t>(idx[base + 0])] = a == b ? 0.9 : -0.2;
      w[static_cast<std::size_t>(idx[base + 1])] = a == b ? 1.0 : 0.0;
    }
  truth.set_parameters(w);
  return truth;
}

std::vector<LabelledCrfGraph> sampled(const CrfModel& truth, int count, std::mt19937& rng) {
  return testing::sampled_graphs(truth, count, 6, 0.6, false, 6, rng);
}

// One variant: the linear unary and full edge matrices of the truths above.
std::vector<ModelVariant> full_variant() {
  return {{"full", small_model(3, 1, 1, UnaryMode::kLinear, TieKind::kFull)}};
}

SelectionOptions small_grid() {
  SelectionOptions o;
  o.grid.l2_node = {1e-2, 1.0};
  o.grid.l2_edge = {1e-2, 1.0, 100.0};
  o.folds = 3;
  return o;
}

// One candidate's inner fold redone by hand: trained from zero on the fold's
// training graphs (without edges for "no edges"); returns the model and the
// fold's test graphs as the candidate sees them.
std::pair<CrfModel, std::vector<LabelledCrfGraph>> fit_fold_by_hand(const CrfModel& prototype,
                                                                    const std::vector<LabelledCrfGraph>& graphs,
                                                                    const Fold& fold, const SelectionCandidate& c) {
  std::vector<LabelledCrfGraph> train_set;
  std::vector<LabelledCrfGraph> test_set;
  for (int i : fold.train) train_set.push_back(graphs[static_cast<std::size_t>(i)]);
  for (int i : fold.test) test_set.push_back(graphs[static_cast<std::size_t>(i)]);
  if (c.l2_edge == kNoEdges) {
    train_set = drop_edges(train_set);
    test_set = drop_edges(test_set);
  }
  CrfModel m = prototype;
  ObjectiveOptions o;
  o.l2_node = c.l2_node;
  o.l2_edge = c.l2_edge == kNoEdges ? 0.0 : c.l2_edge;
  train(m, train_set, o, {});
  return {std::move(m), std::move(test_set)};
}

TEST(ModelSelection, ScoresAreThoseOfTrainingAndTestingEachInnerFold) {
  std::mt19937 rng(11);
  const CrfModel truth = context_truth();
  const auto graphs = sampled(truth, 36, rng);
  const CrfModel prototype = small_model(3, 1, 1, UnaryMode::kLinear, TieKind::kFull);
  const std::vector<ModelVariant> variants{{"full", prototype}};
  const auto icm = make_map_solver(Method::kIcm);
  ObjectiveOptions po;
  TrainerOptions to;
  const SelectionResult r = select_hyperparameters(variants, graphs, po, to, *icm, small_grid());
  ASSERT_EQ(r.candidates.size(), 2u + 3u);
  EXPECT_EQ(r.folds, 3);
  EXPECT_EQ(r.scheme, "groups in 3 folds");

  // Recompute one candidate of each step by hand.
  const auto folds = inner_folds(graphs, 3);
  for (const std::size_t k : {std::size_t{0}, std::size_t{3}}) {
    const SelectionCandidate& c = r.candidates[k];
    int correct = 0;
    int total = 0;
    ASSERT_EQ(c.fold_correct.size(), folds.size());
    ASSERT_EQ(c.fold_total.size(), folds.size());
    for (std::size_t fi = 0; fi < folds.size(); ++fi) {
      const int correct_before = correct;
      const int total_before = total;
      const auto [m, test_set] = fit_fold_by_hand(prototype, graphs, folds[fi], c);
      const auto pred = predict(m, test_set, *icm);
      for (std::size_t g = 0; g < test_set.size(); ++g)
        for (std::size_t i = 0; i < test_set[g].labels.size(); ++i) {
          ++total;
          correct += pred[g][i] == test_set[g].labels[i];
        }
      EXPECT_EQ(c.fold_correct[fi], correct - correct_before) << "candidate " << k << ", fold " << fi;
      EXPECT_EQ(c.fold_total[fi], total - total_before) << "candidate " << k << ", fold " << fi;
    }
    EXPECT_EQ(c.correct, correct) << "candidate " << k;
    EXPECT_EQ(c.total, total) << "candidate " << k;
  }
  // The chosen one has the best score; among equals the strongest.
  const SelectionCandidate* best = r.best();
  ASSERT_NE(best, nullptr);
  for (const SelectionCandidate& c : r.candidates) EXPECT_LE(c.accuracy(), best->accuracy());
}

TEST(ModelSelection, ContextThatDecidesIsKeptAndTheResultDoesNotDependOnThreads) {
  std::mt19937 rng(3);
  const auto graphs = sampled(context_truth(), 48, rng);
  const std::vector<ModelVariant> variants = full_variant();
  const auto icm = make_map_solver(Method::kIcm);
  SelectionOptions one = small_grid();
  one.num_threads = 1;
  SelectionOptions three = small_grid();
  three.num_threads = 3;
  const SelectionResult a = select_hyperparameters(variants, graphs, {}, {}, *icm, one);
  const SelectionResult b = select_hyperparameters(variants, graphs, {}, {}, *icm, three);
  EXPECT_EQ(a, b);
  ASSERT_NE(a.best(), nullptr);
  EXPECT_NE(a.best()->l2_edge, kNoEdges) << "the context of this model decides; the local model must lose";
  EXPECT_EQ(a.best()->variant, "full");
}

TEST(ModelSelection, EdgesThatCarryNothingLoseToTheLocalModel) {
  // Labels from a model without edges; the edges' features are noise.
  std::mt19937 rng(5);
  CrfModel truth = small_model(3, 1, 1, UnaryMode::kLinear, TieKind::kFull);
  std::vector<double> w(static_cast<std::size_t>(truth.num_parameters()), 0.0);
  for (int l = 0; l < 3; ++l) {
    w[static_cast<std::size_t>(l * 2)] = 1.2 * (l - 1);
    w[static_cast<std::size_t>(l * 2 + 1)] = 0.3 * l;
  }
  truth.set_parameters(w);
  const auto graphs = sampled(truth, 30, rng);
  const std::vector<ModelVariant> variants = full_variant();
  const auto icm = make_map_solver(Method::kIcm);
  SelectionOptions o = small_grid();
  o.grid.l2_edge = {1e-3, 1e-2};  // only weak edge regularisation competes with no edges
  const SelectionResult r = select_hyperparameters(variants, graphs, {}, {}, *icm, o);
  ASSERT_NE(r.best(), nullptr);
  EXPECT_EQ(r.best()->l2_edge, kNoEdges);
}

TEST(ModelSelection, TrainSelectedUsesTheChoiceAndRecordsIt) {
  std::mt19937 rng(8);
  const auto graphs = sampled(context_truth(), 24, rng);
  const std::vector<ModelVariant> variants{{"full", small_model(3, 1, 1, UnaryMode::kLinear, TieKind::kFull)},
                                           {"potts", small_model(3, 1, 1, UnaryMode::kLinear, TieKind::kPotts)}};
  const auto icm = make_map_solver(Method::kIcm);
  const SelectedModel m = train_selected(variants, graphs, {}, {}, *icm, small_grid());
  ASSERT_TRUE(m.training.selection.has_value());
  const SelectionCandidate* best = m.training.selection->best();
  ASSERT_NE(best, nullptr);
  EXPECT_EQ(m.training.l2_node, best->l2_node);
  EXPECT_EQ(m.training.l2_edge, best->l2_edge);
  if (best->l2_edge != kNoEdges) {
    EXPECT_EQ(m.variant, best->variant);
    EXPECT_EQ(m.model.num_parameters(),
              (best->variant == "potts" ? variants[1] : variants[0]).prototype.num_parameters());
  }
  EXPECT_EQ(m.training.selection->candidates.size(), 2u + 2u * 3u);

  // The model file keeps the selection, "no edges" included.
  TrainingSummary s = m.training;
  s.selection->candidates.front().l2_edge = kNoEdges;
  const CrfModelFile back = parse_crf_model(format_crf_model(m.model, s));
  ASSERT_TRUE(back.training.has_value());
  ASSERT_TRUE(back.training->selection.has_value());
  EXPECT_EQ(*back.training->selection, *s.selection);
  EXPECT_EQ(back.training->objective, "pseudo-likelihood");
}

// Labels that follow the recogniser's confidences through a permutation (it
// calls class l "l + 1"): confidence_features can learn that, Eq. 7's
// confidence_scaled cannot.
std::vector<LabelledCrfGraph> permuted_confidence_data(int count, std::mt19937& rng) {
  CrfModel truth = small_model(3, 1, 1, UnaryMode::kConfidenceFeatures, TieKind::kFull);
  std::vector<double> w(static_cast<std::size_t>(truth.num_parameters()), 0.0);
  const int nf = truth.node_type(0).num_effective_features();  // f0, bias, log c0..c2
  for (int l = 0; l < 3; ++l) w[static_cast<std::size_t>(l * nf + 2 + (l + 1) % 3)] = 1.5;
  truth.set_parameters(w);
  return testing::sampled_graphs(truth, count, 6, 0.4, true, 6, rng);
}

TEST(ModelSelection, EachUnaryModeHasItsOwnLocalStepAndTheBetterModeWins) {
  std::mt19937 rng(21);
  const auto graphs = permuted_confidence_data(36, rng);
  const CrfModel scaled = small_model(3, 1, 1, UnaryMode::kConfidenceScaled, TieKind::kFull);
  const CrfModel features = small_model(3, 1, 1, UnaryMode::kConfidenceFeatures, TieKind::kFull);
  const std::vector<ModelVariant> variants{{"scaled", scaled}, {"features", features}};
  const auto icm = make_map_solver(Method::kIcm);
  const SelectionOptions o = small_grid();
  const SelectionResult r = select_hyperparameters(variants, graphs, {}, {}, *icm, o);
  // Step 1 twice (2 strengths each, named by their group), then step 2 per
  // variant (3 strengths each).
  ASSERT_EQ(r.candidates.size(), 2u * 2u + 2u * 3u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(r.candidates[k].l2_edge, kNoEdges);
    EXPECT_EQ(r.candidates[k].variant, k < 2 ? "scaled" : "features");
  }
  // Each group's local step scores what a selection of that variant alone
  // scores, and its step 2 uses that group's best l2_node.
  for (std::size_t v = 0; v < 2; ++v) {
    const SelectionResult alone = select_hyperparameters({&variants[v], 1}, graphs, {}, {}, *icm, o);
    ASSERT_EQ(alone.candidates.size(), 2u + 3u);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(r.candidates[2 * v + k].correct, alone.candidates[k].correct) << variants[v].name;
      EXPECT_EQ(r.candidates[2 * v + k].total, alone.candidates[k].total) << variants[v].name;
    }
    for (std::size_t k = 0; k < 3; ++k) {
      const SelectionCandidate& c = r.candidates[4 + 3 * v + k];
      EXPECT_EQ(c.variant, variants[v].name);
      EXPECT_EQ(c.l2_node, alone.candidates[2 + k].l2_node);
      EXPECT_EQ(c.correct, alone.candidates[2 + k].correct);
    }
  }
  ASSERT_NE(r.best(), nullptr);
  EXPECT_EQ(r.best()->variant, "features") << "the permuted recogniser is learnt only with confidence features";

  const SelectedModel m = train_selected(variants, graphs, {}, {}, *icm, o);
  EXPECT_EQ(m.variant, "features");
  EXPECT_EQ(m.model.node_type(0).unary_mode, UnaryMode::kConfidenceFeatures);
}

TEST(ModelSelection, OneGraphCannotBeSelectedAndSaysSo) {
  std::mt19937 rng(9);
  const auto graphs = sampled(context_truth(), 1, rng);
  const std::vector<ModelVariant> variants = full_variant();
  const auto icm = make_map_solver(Method::kIcm);
  ObjectiveOptions po;
  po.l2_node = 0.5;
  po.l2_edge = 0.25;
  const SelectedModel m = train_selected(variants, graphs, po, {}, *icm, small_grid());
  ASSERT_TRUE(m.training.selection.has_value());
  EXPECT_EQ(m.training.selection->chosen, -1);
  EXPECT_NE(m.training.selection->note.find("two training graphs"), std::string::npos);
  EXPECT_EQ(m.training.l2_node, 0.5);
  EXPECT_EQ(m.training.l2_edge, 0.25);
}

TEST(ModelSelection, BadOptionsAreRefused) {
  const std::vector<ModelVariant> variants = full_variant();
  const auto icm = make_map_solver(Method::kIcm);
  std::mt19937 rng(1);
  const auto graphs = sampled(context_truth(), 4, rng);
  SelectionOptions o;
  o.folds = 1;
  EXPECT_THROW(select_hyperparameters(variants, graphs, {}, {}, *icm, o), OptionsError);
  o = {};
  o.grid.l2_node = {};
  EXPECT_THROW(select_hyperparameters(variants, graphs, {}, {}, *icm, o), OptionsError);
  o = {};
  o.grid.l2_edge = {-1.0};
  EXPECT_THROW(select_hyperparameters(variants, graphs, {}, {}, *icm, o), OptionsError);
  EXPECT_THROW(select_hyperparameters({}, graphs, {}, {}, *icm, {}), OptionsError);
}

// The log-loss of a candidate, redone by hand: each fold trained from zero,
// the held-out nodes' marginals by enumeration.
TEST(ModelSelection, LogLossIsMinusTheLogOfEachHeldOutNodesMarginal) {
  std::mt19937 rng(11);
  const auto graphs = sampled(context_truth(), 24, rng);
  const CrfModel prototype = small_model(3, 1, 1, UnaryMode::kLinear, TieKind::kFull);
  const std::vector<ModelVariant> variants{{"full", prototype}};
  const auto icm = make_map_solver(Method::kIcm);
  SelectionOptions o = small_grid();
  o.score = SelectionScore::kLogLoss;
  o.marginal_method = Method::kJunctionTree;
  const SelectionResult r = select_hyperparameters(variants, graphs, {}, {}, *icm, o);
  EXPECT_EQ(r.score, SelectionScore::kLogLoss);
  EXPECT_EQ(r.marginal_solver, "junction-tree");
  // The fits and their accuracies are those of the accuracy score.
  const SelectionResult by_accuracy = select_hyperparameters(variants, graphs, {}, {}, *icm, small_grid());
  ASSERT_EQ(r.candidates.size(), by_accuracy.candidates.size());
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    EXPECT_EQ(r.candidates[k].correct, by_accuracy.candidates[k].correct);
    EXPECT_EQ(r.candidates[k].fold_correct, by_accuracy.candidates[k].fold_correct);
  }

  const auto brute = make_marginal_solver(Method::kBruteForce);
  const auto folds = inner_folds(graphs, 3);
  for (const std::size_t k : {std::size_t{0}, std::size_t{3}}) {
    const SelectionCandidate& c = r.candidates[k];
    ASSERT_EQ(c.fold_log_loss_sum.size(), folds.size());
    double sum = 0.0;
    for (std::size_t fi = 0; fi < folds.size(); ++fi) {
      const auto [m, test_set] = fit_fold_by_hand(prototype, graphs, folds[fi], c);
      double fold = 0.0;
      for (const LabelledCrfGraph& g : test_set) {
        const MarginalResult mr = brute->solve(instantiate(m, g.graph));
        for (std::size_t i = 0; i < g.labels.size(); ++i) fold -= std::log(mr.variable_beliefs[i](g.labels[i]));
      }
      EXPECT_NEAR(c.fold_log_loss_sum[fi], fold, 5e-3 * fold) << "candidate " << k << ", fold " << fi;
      sum += fold;
    }
    EXPECT_NEAR(c.log_loss_sum, sum, 5e-3 * sum);
    EXPECT_NEAR(c.log_loss(), sum / c.total, 5e-3 * sum / c.total);
    EXPECT_GT(c.log_loss(), 0.0);
  }
  // The pick is the lowest mean log-loss.
  ASSERT_NE(r.best(), nullptr);
  for (const SelectionCandidate& c : r.candidates) EXPECT_GE(c.log_loss(), r.best()->log_loss());

  SelectionOptions bad = o;
  bad.marginal_method = Method::kIcm;
  EXPECT_THROW(select_hyperparameters(variants, graphs, {}, {}, *icm, bad), OptionsError);
}

SelectionCandidate scored(double l2_node, double l2_edge, std::vector<int> fold_correct, std::vector<int> fold_total,
                          std::string variant = "v") {
  SelectionCandidate c;
  c.variant = std::move(variant);
  c.l2_node = l2_node;
  c.l2_edge = l2_edge;
  for (std::size_t f = 0; f < fold_total.size(); ++f) {
    c.correct += fold_correct[f];
    c.total += fold_total[f];
  }
  c.fold_correct = std::move(fold_correct);
  c.fold_total = std::move(fold_total);
  return c;
}

TEST(SelectionRule, StandardErrorIsTheFoldsSpreadOverTheRootOfTheirNumber) {
  // Fold accuracies 0.8, 0.6, 0.7: sample standard deviation 0.1, three folds.
  EXPECT_NEAR(scored(1, 1, {8, 6, 7}, {10, 10, 10}).standard_error(), 0.1 / std::sqrt(3.0), 1e-12);
  // A fold without held-out nodes is left out: 0.9 and 0.7 over two folds.
  EXPECT_NEAR(scored(1, 1, {9, 0, 7}, {10, 0, 10}).standard_error(), std::sqrt(0.02) / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(scored(1, 1, {9}, {10}).standard_error(), 0.0);
  EXPECT_EQ(SelectionCandidate{}.standard_error(), 0.0);  // no fold counts kept
}

TEST(SelectionRule, OneSeTakesTheStrongestRegularisationWithinOneStandardErrorOfTheBest) {
  // Best: 80 / 100, folds 0.9 and 0.7, standard error 0.1: the threshold is 0.70.
  const std::vector<SelectionCandidate> c{
      scored(0.01, 0.1, {45, 35}, {50, 50}),       // 0.80, the best
      scored(0.01, 1.0, {38, 37}, {50, 50}),       // 0.75, within
      scored(0.01, 10.0, {33, 32}, {50, 50}),      // 0.65, outside
      scored(0.01, kNoEdges, {35, 34}, {50, 50}),  // 0.69, outside
      scored(0.001, 1.0, {36, 36}, {50, 50}),      // 0.72, within, but a weaker l2_node than c[1]
  };
  EXPECT_EQ(choose_candidate(c, SelectionRule::kBest), 0);
  EXPECT_EQ(choose_candidate(c, SelectionRule::kOneSe), 1);

  // "No edges" within the band is the strongest of all.
  std::vector<SelectionCandidate> d = c;
  d[3] = scored(0.01, kNoEdges, {36, 36}, {50, 50});  // 0.72
  EXPECT_EQ(choose_candidate(d, SelectionRule::kOneSe), 3);
  EXPECT_EQ(choose_candidate(d, SelectionRule::kBest), 0);

  // Equal strengths (two variants): the higher accuracy.
  const std::vector<SelectionCandidate> e{scored(0.1, 1.0, {40, 40}, {50, 50}, "a"),
                                          scored(0.1, 10.0, {36, 37}, {50, 50}, "a"),
                                          scored(0.1, 10.0, {38, 37}, {50, 50}, "b")};
  EXPECT_EQ(choose_candidate(e, SelectionRule::kOneSe), 0) << "equal folds: no spread, the best alone";
  const std::vector<SelectionCandidate> f{scored(0.1, 1.0, {45, 35}, {50, 50}, "a"),
                                          scored(0.1, 10.0, {36, 37}, {50, 50}, "a"),
                                          scored(0.1, 10.0, {38, 37}, {50, 50}, "b")};
  EXPECT_EQ(choose_candidate(f, SelectionRule::kOneSe), 2);

  // Without fold counts the standard error is 0 and one-se is best.
  std::vector<SelectionCandidate> g = c;
  for (SelectionCandidate& x : g) x.fold_correct.clear(), x.fold_total.clear();
  EXPECT_EQ(choose_candidate(g, SelectionRule::kOneSe), 0);
  EXPECT_EQ(choose_candidate({}, SelectionRule::kOneSe), -1);
}

TEST(SelectionRule, PairedSeComparesFoldByFold) {
  // The best, 0.80 (folds 0.90, 0.70). A candidate whose folds follow the
  // best's 0.02 lower (0.88, 0.68): deficit mean 0.02, no spread, so not
  // within. One whose deficits are -0.02 and 0.06 (folds 0.92, 0.64): mean
  // 0.02, standard error 0.04, within.
  const std::vector<SelectionCandidate> c{scored(0.01, 0.1, {45, 35}, {50, 50}), scored(0.01, 1.0, {44, 34}, {50, 50}),
                                          scored(0.01, 0.5, {46, 32}, {50, 50})};
  EXPECT_EQ(choose_candidate(c, SelectionRule::kPairedSe), 2);
  // one-se takes the strongest here: both are within 0.80 - 0.10.
  EXPECT_EQ(choose_candidate(c, SelectionRule::kOneSe), 1);
  // Without fold counts, only an equal score is within.
  std::vector<SelectionCandidate> g = c;
  for (SelectionCandidate& x : g) x.fold_correct.clear(), x.fold_total.clear();
  EXPECT_EQ(choose_candidate(g, SelectionRule::kPairedSe), 0);
  g[1].correct = g[0].correct;
  EXPECT_EQ(choose_candidate(g, SelectionRule::kPairedSe), 1);
}

TEST(SelectionRule, TheLogLossScoreComparesMeanLogLosses) {
  // Accuracy prefers a, the log-loss b; the log-loss's standard error comes
  // from the folds' mean log-losses.
  SelectionCandidate a = scored(0.01, 0.1, {45, 35}, {50, 50});  // 0.80
  a.fold_log_loss_sum = {30.0, 40.0};                            // 0.6, 0.8: mean 0.7
  a.log_loss_sum = 70.0;
  SelectionCandidate b = scored(0.01, 1.0, {40, 35}, {50, 50});  // 0.75
  b.fold_log_loss_sum = {25.0, 35.0};                            // 0.5, 0.7: mean 0.6
  b.log_loss_sum = 60.0;
  SelectionCandidate c = scored(0.01, 10.0, {40, 35}, {50, 50});
  c.fold_log_loss_sum = {30.0, 36.0};  // mean 0.66, within 0.6 + se 0.1
  c.log_loss_sum = 66.0;
  const std::vector<SelectionCandidate> v{a, b, c};
  EXPECT_EQ(choose_candidate(v, SelectionRule::kBest, SelectionScore::kAccuracy), 0);
  EXPECT_EQ(choose_candidate(v, SelectionRule::kBest, SelectionScore::kLogLoss), 1);
  EXPECT_NEAR(b.standard_error(SelectionScore::kLogLoss), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(b.score(SelectionScore::kLogLoss), -0.6);
  EXPECT_EQ(choose_candidate(v, SelectionRule::kOneSe, SelectionScore::kLogLoss), 2);
  EXPECT_EQ(to_string(parse_selection_score("log-loss")), "log-loss");
  EXPECT_THROW(parse_selection_score("brier"), OptionsError);
}

TEST(SelectionRule, PreferDefaultKeepsTheDefaultUnlessTheBestBeatsItByMoreThanItsStandardError) {
  const DefaultStrengths defaults{0.001, 1.0};
  // Step 2: the best (0.80, se 0.10) against the best at l2_edge 1 (0.75):
  // a gain of 0.05 is within, so the default stays.
  const std::vector<SelectionCandidate> c{
      scored(0.001, 0.1, {45, 35}, {50, 50}),       // 0.80, se 0.10
      scored(0.001, 1.0, {37, 36}, {50, 50}, "a"),  // 0.73
      scored(0.001, 1.0, {38, 37}, {50, 50}, "b"),  // 0.75: the best at the default
      scored(0.001, kNoEdges, {30, 30}, {50, 50}),  // 0.60
  };
  EXPECT_EQ(choose_candidate(c, SelectionRule::kPreferDefault, SelectionScore::kAccuracy, defaults), 2);
  // A clear gain: 0.80 with no spread (se 0) beats 0.75.
  std::vector<SelectionCandidate> d = c;
  d[0] = scored(0.001, 0.1, {40, 40}, {50, 50});
  EXPECT_EQ(choose_candidate(d, SelectionRule::kPreferDefault, SelectionScore::kAccuracy, defaults), 0);
  // Another default edge strength: 0.1 is the default, and the best.
  EXPECT_EQ(choose_candidate(c, SelectionRule::kPreferDefault, SelectionScore::kAccuracy, {0.001, 0.1}), 0);
  // No candidate at the default: the best.
  EXPECT_EQ(choose_candidate(c, SelectionRule::kPreferDefault, SelectionScore::kAccuracy, {0.001, 3.0}), 0);

  // Step 1 (local models only): the default is an l2_node.
  const std::vector<SelectionCandidate> local{scored(0.001, kNoEdges, {40, 30}, {50, 50}),  // 0.70, se 0.10
                                              scored(0.01, kNoEdges, {40, 38}, {50, 50}),   // 0.78, se 0.02
                                              scored(0.1, kNoEdges, {39, 38}, {50, 50})};   // 0.77
  EXPECT_EQ(choose_candidate(local, SelectionRule::kPreferDefault, SelectionScore::kAccuracy, defaults), 1)
      << "0.78 beats the default's 0.70 by more than its own 0.02";
  EXPECT_EQ(choose_candidate(local, SelectionRule::kPreferDefault, SelectionScore::kAccuracy, {0.1, 1.0}), 2)
      << "0.78 beats 0.77 by less than 0.02";
}

TEST(SelectionRule, NamesParseAndBadNamesAreRefused) {
  for (std::string_view n : selection_rule_names()) EXPECT_EQ(to_string(parse_selection_rule(n)), n);
  EXPECT_EQ(parse_selection_rule("one-se"), SelectionRule::kOneSe);
  try {
    (void)parse_selection_rule("median");
    FAIL() << "no error";
  } catch (const OptionsError& e) {
    EXPECT_STREQ(e.what(), "unknown selection rule 'median' (expected best, one-se, paired-se or prefer-default)");
  }
}

// The search's choice under one-se, redone by hand from its scored
// candidates: each local step within its own band, then the step-2
// candidates and the local pick.
TEST(ModelSelection, OneSeChoosesAsTheRuleSaysAtEachStep) {
  std::mt19937 rng(21);
  const auto graphs = sampled(context_truth(), 36, rng);
  const std::vector<ModelVariant> variants = full_variant();
  const auto icm = make_map_solver(Method::kIcm);
  SelectionOptions o = small_grid();
  o.grid.l2_node = {1e-3, 1e-2, 0.1, 1.0};
  o.grid.l2_edge = {1e-3, 1e-2, 0.1, 1.0, 10.0};
  o.rule = SelectionRule::kOneSe;
  const SelectionResult r = select_hyperparameters(variants, graphs, {}, {}, *icm, o);
  EXPECT_EQ(r.rule, SelectionRule::kOneSe);
  ASSERT_EQ(r.candidates.size(), 4u + 5u);

  const auto by_hand = [](const std::vector<SelectionCandidate>& cands) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < cands.size(); ++k) {
      const double a = cands[k].accuracy();
      const double b = cands[best].accuracy();
      if (a > b || (a == b && (cands[k].l2_edge > cands[best].l2_edge ||
                               (cands[k].l2_edge == cands[best].l2_edge && cands[k].l2_node > cands[best].l2_node))))
        best = k;
    }
    const double floor = cands[best].accuracy() - cands[best].standard_error();
    std::size_t pick = best;
    for (std::size_t k = 0; k < cands.size(); ++k) {
      if (cands[k].accuracy() < floor) continue;
      const bool stronger = cands[k].l2_edge > cands[pick].l2_edge ||
                            (cands[k].l2_edge == cands[pick].l2_edge && cands[k].l2_node > cands[pick].l2_node);
      if (stronger) pick = k;
    }
    return pick;
  };
  const std::vector<SelectionCandidate> local(r.candidates.begin(), r.candidates.begin() + 4);
  const std::size_t local_pick = by_hand(local);
  for (std::size_t k = 4; k < r.candidates.size(); ++k) EXPECT_EQ(r.candidates[k].l2_node, local[local_pick].l2_node);
  std::vector<SelectionCandidate> pool{local[local_pick]};
  pool.insert(pool.end(), r.candidates.begin() + 4, r.candidates.end());
  const std::size_t pick = by_hand(pool);
  EXPECT_EQ(r.chosen, pick == 0 ? static_cast<int>(local_pick) : static_cast<int>(3 + pick));
}

}  // namespace
}  // namespace pgm
