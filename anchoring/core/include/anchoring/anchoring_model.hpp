#pragma once
// The anchoring model file: one versioned JSON document holding everything
// `anchoring train` learns — the CRF of joint object recognition (Section
// 4.3, in pgm's model format, embedded) and the object-anchor similarity SVM
// (Section 4.2.1) — with the categories and the context range and gating
// radius the training data were built with.
//
//   {"format": "anchoring-model", "version": 1,
//    "categories": [...], "context_range": 0.6, "gating_radius": 1.0,
//    "crf": { pgm-crf-model document, docs/pgm/crf.md },
//    "similarity": {"feature_set": "a", "num_categories": 9, "mean": [...],
//                   "scale": [...], "normal": [...], "offset": ...}}

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "anchoring/similarity.hpp"
#include "pgm/crf_model.hpp"
#include "pgm/crf_trainer.hpp"

namespace anchoring {

inline constexpr int kAnchoringModelVersion = 1;

/// A malformed model file; the message names the file and the field.
class AnchoringModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AnchoringModel {
  std::vector<std::string> categories;
  /// The CRF: node type "object" (classes = categories, Table 2 features),
  /// edge type "object_object" (Table 3 features plus the bias), see
  /// make_crf_model().
  pgm::CrfModel crf;
  std::optional<pgm::TrainingSummary> crf_training;
  SimilarityModel similarity;
  /// Context range (metres) of the scene graphs the CRF was trained on; the
  /// system uses it unless told otherwise.
  double context_range = 0.6;
  /// Gating radius (metres) used when collecting the similarity pairs.
  double gating_radius = 1.0;
};

/// How the CRF's edge weights are shared.
enum class CrfSharing {
  /// The paper's: a full K x K matrix per Table 3 feature and for the bias
  /// (6 x K x K weights, the paper's 486).
  kPaper,
  /// One Potts weight per Table 3 feature (how the feature changes the odds
  /// that the two objects share their class) and a symmetric K x K
  /// co-occurrence matrix on the bias: 5 + K (K + 1) / 2 weights.
  kCooccurrence,
};
/// "paper", "cooccurrence".
std::string to_string(CrfSharing s);
/// Throws std::invalid_argument listing the names.
CrfSharing parse_crf_sharing(const std::string& name);

/// An untrained CRF with the scene schema of anchoring/scene_features.hpp
/// over `categories`: unary without bias (7 x K weights, as the paper's
/// count of 63), the Table 3 bias on the edge type, edge weights shared as
/// `sharing` says, the given unary mode (Eq. 7 by default).
pgm::CrfModel make_crf_model(const std::vector<std::string>& categories,
                             pgm::UnaryMode unary_mode = pgm::UnaryMode::kConfidenceScaled,
                             CrfSharing sharing = CrfSharing::kPaper);

std::string format_anchoring_model(const AnchoringModel& model);
/// `source` names the text in error messages.
AnchoringModel parse_anchoring_model(const std::string& text, const std::string& source = "<model>");
/// Writes through a temporary file renamed into place; throws AnchoringModelError.
void write_anchoring_model(const std::filesystem::path& path, const AnchoringModel& model);
AnchoringModel read_anchoring_model(const std::filesystem::path& path);

}  // namespace anchoring
