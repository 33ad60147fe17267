#pragma once
// The CRF model file: a versioned JSON document holding the node and edge
// types (classes, feature names, bias, unary mode, weight ties), the
// standardisation, all weights and the training summary. Specified in
// docs/pgm/crf.md ("Model file format"); numbers are written so that a file
// read back gives bit-identical weights.

#include <filesystem>
#include <optional>
#include <string>

#include "pgm/crf_model.hpp"
#include "pgm/training_summary.hpp"
#include "pgm/format_error.hpp"

namespace pgm {

struct CrfModelFile {
  CrfModel model;
  std::optional<TrainingSummary> training;
};

/// The model as JSON text (format "pgm-crf-model", version 1).
std::string format_crf_model(const CrfModel& model, const std::optional<TrainingSummary>& training = std::nullopt);
/// Writes through a temporary file renamed into place; throws FormatError.
void write_crf_model(const std::filesystem::path& path, const CrfModel& model,
                     const std::optional<TrainingSummary>& training = std::nullopt);

/// Parses model text; throws FormatError naming `source` and the JSON field
/// (e.g. "edge_types[0].weights[2].matrix") with what was expected.
CrfModelFile parse_crf_model(const std::string& text, const std::string& source = "<model>");
CrfModelFile read_crf_model(const std::filesystem::path& path);

}  // namespace pgm
