#pragma once
// The two figures of `anchoring evaluate` (docs/anchoring/evaluation.md) as
// PNG files drawn with cairo: the confusion matrix of Fig. 12 and the
// similarity pairs of Fig. 11. They take the figures' data rather than
// EvaluationResults (anchoring/evaluation.hpp), so the visual part needs
// only core; anchoring/evaluation_report.hpp gives the title of Fig. 12.
//
// Both write through a temporary file and a rename
// (anchoring/png_file.hpp): on failure `path` is left as it was and
// std::runtime_error names the file and cairo's reason.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "anchoring/similarity.hpp"

namespace anchoring {

/// Fig. 12: a k x k confusion matrix, rows the truth, columns the predicted
/// category. confusion[i][j] is the count of truth categories[i] predicted
/// as categories[j]; each cell shows its count on a shade of its share of
/// the row (white 0, dark blue 1). `title` is the line above the matrix.
/// The image is (130 + 56 k) x (140 + 56 k) pixels.
/// Precondition: `confusion` has k rows of k entries, k = categories.size().
void write_confusion_png(const std::vector<std::string>& categories, const std::vector<std::vector<int>>& confusion,
                         const std::string& title, const std::filesystem::path& path);

/// Fig. 11: the object-anchor pairs of feature set (a), one dot per sample
/// (raw distance in m, diff_object_types_norm, same: 1 or 0), green for the
/// same object and red for different objects, and the decision boundary of
/// `boundary` as a blue line when it is trained on these two features. The
/// axes run from 0 to 1.05 times the largest value (1 when there is none).
/// The image is 640 x 480 pixels.
void write_similarity_png(const std::vector<std::array<double, 3>>& samples, const SimilarityModel& boundary,
                          const std::filesystem::path& path);

}  // namespace anchoring
