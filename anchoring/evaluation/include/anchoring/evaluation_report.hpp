#pragma once
// The text outputs of `anchoring evaluate` (docs/anchoring/evaluation.md):
// results.json, every figure of an EvaluationResults by stable keys with the
// command and the options that produced it, and report.md, the tables of
// Section 5 (Tables 4-7), the removed-object scores, the timings and the
// per-scene summary in markdown. The two images the report shows
// (confusion.png, similarity.png) are drawn by the visual part
// (anchoring/evaluation_figures.hpp); this part does not link cairo.
//
// `command` is the command line to quote, `options` the options as the
// command reports them (a JSON object); both are written as given.
// Every function here requires r.accuracy to hold an entry for each of
// kTable7Methods (run_evaluation fills them) and throws std::out_of_range
// otherwise.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "anchoring/evaluation.hpp"

namespace anchoring {

/// The document of results.json: to_json(r) with "command" and "options".
nlohmann::json evaluation_results_json(const EvaluationResults& r, const std::string& command,
                                       const nlohmann::json& options);

/// The text of report.md. Percentages and figures have two decimals, the
/// per-graph and per-frame timings are in ms with three.
std::string evaluation_report_markdown(const EvaluationResults& r, const std::string& command,
                                       const nlohmann::json& options);

/// The title of Fig. 12: the CRF+A+Loc accuracy per track and the number of
/// tracks, "CRF+A+Loc per track: accuracy 75.00 % (8 tracks)".
std::string confusion_figure_title(const EvaluationResults& r);

/// Writes dir/results.json and dir/report.md (pgm/output_file.hpp: through
/// a temporary file and a rename). `dir` must exist. Throws pgm::OutputError
/// naming the file when one cannot be written.
void write_evaluation_outputs(const std::filesystem::path& dir, const EvaluationResults& r, const std::string& command,
                              const nlohmann::json& options);

}  // namespace anchoring
