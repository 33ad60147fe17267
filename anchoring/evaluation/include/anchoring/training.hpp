#pragma once
// Training data from recordings with ground truth, and the training of both
// learnt parts of the system (the `anchoring train` program).
//
// Section 5.3.1: the system is run with "perfect" object association — new
// track ids are associated to the right untracked anchor by ground truth
// instead of the SVM and the Hungarian method — and for every combination of
// a new track id (or, without track ids, a detection) and an untracked
// anchor in the gating region one similarity sample is recorded, labelled
// "same object" when both are the same physical object. The same run yields
// the CRF's training scene graphs: on every frame (or every N-th) the scene
// graph of Section 4.3.2 over the anchors, with their last boxes and
// confidence vectors, labelled with the true categories; artifacts (truth
// object null) are left out of the graphs.

#include <filesystem>
#include <functional>
#include <optional>
#include <string_view>
#include <string>
#include <vector>

#include "anchoring/anchoring_model.hpp"
#include "anchoring/anchoring_system.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/similarity.hpp"
#include "features/similarity_features.hpp"
#include "pgm/crf_dataset.hpp"
#include "pgm/crf_trainer.hpp"
#include "pgm/methods.hpp"
#include "pgm/model_selection.hpp"
#include "pgm/training_objective.hpp"

namespace anchoring {

struct TrainingDataOptions {
  features::SimilarityFeatureSet feature_set = features::SimilarityFeatureSet::kA;
  /// Gating radius (metres) for the similarity pairs, as AnchoringOptions.
  double gating_radius = 1.0;
  /// Context range (metres) of the training scene graphs, as SceneGraphOptions.
  double context_range = 0.6;
  /// Every frame_stride-th frame gives a CRF training graph (>= 1); consecutive
  /// frames of a stop are nearly identical.
  int frame_stride = 1;
  /// Throws pgm::OptionsError naming the bad field.
  void validate() const;
};

struct TrainingData {
  std::vector<std::string> categories;
  std::vector<SimilaritySample> similarity;
  std::vector<pgm::LabelledCrfGraph> graphs;
  int recordings = 0;
  long frames = 0;
};

/// Reads the whole recording and appends its samples and graphs to `out`.
/// The first recording sets out.categories; later ones must have the same
/// (RecordingError otherwise). Every detection must carry ground truth
/// (RecordingError naming the line otherwise).
void collect_training_data(RecordingReader& reader, const TrainingDataOptions& options, TrainingData& out);

/// Which scene graphs the CRF is trained on.
enum class CrfTrainingGraphs {
  /// The graphs the pipeline itself builds on the training recordings (its
  /// own association with the trained similarity SVM, its duplicates and
  /// losses): what the CRF meets at run time. Each anchor is labelled with the
  /// true category of the object most of its detections came from; anchors of
  /// artifacts are left out.
  kPipeline,
  /// The graphs of the perfect-association run (Section 5.3.1).
  kPerfect,
  /// Both.
  kBoth,
};
std::string to_string(CrfTrainingGraphs g);
/// "pipeline" / "perfect" / "both"; throws pgm::OptionsError otherwise.
CrfTrainingGraphs parse_crf_training_graphs(std::string_view name);

/// Runs the anchoring pipeline of `system_options` (joint recognition off:
/// the graphs do not depend on the CRF) with `model`'s similarity SVM over
/// the recording, and appends the labelled scene graph of every
/// `options.frame_stride`-th frame to `out` (see kPipeline). Every detection
/// must carry ground truth (RecordingError otherwise).
void collect_pipeline_graphs(RecordingReader& reader, const AnchoringModel& model,
                             const AnchoringOptions& system_options, const TrainingDataOptions& options,
                             std::vector<pgm::LabelledCrfGraph>& out);

/// The CRF objective the system trains with: pgm's defaults except L2 1e-3
/// on the unary weights and 1 on the pairwise weights, the strengths used
/// when none is selected (AnchoringTrainingOptions::selection empty, or both
/// given as numbers) and those `--select-rule prefer-default` keeps. 1 was
/// better than 0.1 and 0.3 with the log-confidence unary on each of the
/// study datasets of seeds 101 and 3 (never reported;
/// docs/anchoring/pipeline.md). They are no longer the default: like `pgm
/// train`, the system selects its strengths by inner cross-validation
/// (docs/pgm/training.md, "Learning defaults of the two programs").
pgm::ObjectiveOptions default_crf_objective();

/// How the system selects its CRF's L2 strengths (by default, `--l2-node
/// auto --l2-edge auto`): pgm's defaults (5 inner
/// folds by scene, the documented grid) with each inner fold training on at
/// most 500 scene graphs taken evenly, as consecutive frames are alike (on
/// the study seed 1, never reported, 500 graphs chose as all 1764 did in a
/// third of the time; docs/anchoring/pipeline.md).
pgm::SelectionOptions default_crf_selection();

/// `base` with each strength that is given as a one-point grid; a given
/// l2_edge also leaves "no edges" out of the candidates. With both given, the
/// selection chooses only among unary modes and sharings.
pgm::SelectionOptions with_fixed_strengths(pgm::SelectionOptions base, std::optional<double> l2_node,
                                           std::optional<double> l2_edge);

struct AnchoringTrainingOptions {
  TrainingDataOptions data;
  SimilarityTrainingOptions similarity;  // its feature_set is taken from `data`
  /// How the local recogniser's confidences enter the CRF. With more than
  /// one, the choice is made by inner cross-validation over the training
  /// scenes (with every sharing, and the strengths as `selection` says, or
  /// the objective's as one-point grids when it is empty); otherwise the
  /// first is trained. The default, as `pgm train`'s (`--unary-mode auto`),
  /// is the choice between the paper's Eq. 7 (kConfidenceScaled) and
  /// kConfidenceFeatures, which gives each class learnt weights on the K
  /// log-confidences (w_l . [f, log c]), so the CRF learns how far to trust
  /// the recogniser per class and which of its mistakes are systematic. On
  /// the study seeds 101 and 3 (never reported) kConfidenceFeatures gave
  /// CRF+A+Loc 94.8, 95.2 and 93.9 % against 90.4, 86.9 and 87.7 % for Eq. 7,
  /// with the small objects at 93 to 95 % instead of 77 to 85 %
  /// (docs/anchoring/pipeline.md); on the study seeds 101, 3 and 4 the
  /// choice took it in every fold (docs/pgm/training.md, "Learning defaults
  /// of the two programs").
  std::vector<pgm::UnaryMode> unary_modes = {pgm::UnaryMode::kConfidenceScaled, pgm::UnaryMode::kConfidenceFeatures};
  /// Edge weight sharing of the CRF; with more than one, the selection
  /// (when enabled) chooses among them by inner cross-validation, otherwise
  /// the first is trained.
  std::vector<CrfSharing> sharing = {CrfSharing::kPaper};
  pgm::ObjectiveOptions objective = default_crf_objective();
  /// When set (the default, default_crf_selection(), as `pgm train`'s
  /// pgm::kDefaultL2Strength), the L2 strengths of the CRF are chosen by
  /// inner cross-validation over the training scenes
  /// (pgm/model_selection.hpp); its grid's l2_node / l2_edge may be
  /// one-point grids (with_fixed_strengths). Empty: those of `objective`
  /// (with the unary modes chosen on one-point grids).
  std::optional<pgm::SelectionOptions> selection = default_crf_selection();
  pgm::TrainerOptions trainer;
  /// The MAP method that scores the selection's candidates (the system's
  /// default inference method).
  pgm::SolverSpec selection_method;
  /// The perfect-association graphs by default: on the study seed (101,
  /// never reported) they gave 89.1 % against the pipeline's 87.4 %
  /// (docs/anchoring/pipeline.md).
  CrfTrainingGraphs graphs = CrfTrainingGraphs::kPerfect;
};

/// Trains the CRF (standardised features; the L2 strengths selected inside
/// data.graphs unless options.selection is empty) on data.graphs
/// and the similarity SVM on data.similarity. Throws std::invalid_argument
/// when a part has no usable data.
AnchoringModel train_anchoring_model(const TrainingData& data, const AnchoringTrainingOptions& options);

/// The CRF part of train_anchoring_model alone (`crf`, `crf_training`, the
/// categories and ranges); `similarity` is left untrained.
AnchoringModel train_anchoring_crf(const TrainingData& data, const AnchoringTrainingOptions& options);

/// The similarity SVM alone, from data.similarity (as train_anchoring_model).
SimilarityModel train_similarity_model(const TrainingData& data, const AnchoringTrainingOptions& options);

/// The CRF's training graphs as options.graphs says: data.graphs (the
/// perfect-association run), the graphs the pipeline of `system_options`
/// builds on `recordings` with the similarity SVM `similarity`, or both.
/// `recordings` must be the recordings `data` was collected from.
std::vector<pgm::LabelledCrfGraph> crf_training_graphs(const TrainingData& data, const SimilarityModel& similarity,
                                                       const std::vector<std::filesystem::path>& recordings,
                                                       const AnchoringTrainingOptions& options,
                                                       const AnchoringOptions& system_options);

}  // namespace anchoring
