#pragma once
// Reading and writing a model file whose format is chosen by its extension:
// `.uai` (uai_format.hpp) or `.fg` (fg_format.hpp).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "pgm/fg_format.hpp"

namespace pgm {

enum class ModelFormat {
  kUai,  // UAI inference competition (.uai)
  kFg,   // libDAI factor graph (.fg)
};

/// The format of `path` by its extension (case-insensitive); throws
/// FormatError for any other extension.
ModelFormat model_format_of(const std::filesystem::path& path);

/// Reads a .uai or .fg model. For .uai, labels are 0..n-1.
LabelledGraph read_model(const std::filesystem::path& path);

/// Writes a .uai or .fg model (temporary file + rename). `.uai` has no
/// variable names: labels are dropped and variables are written by index.
void write_model(const FactorGraph& graph, std::span<const std::int64_t> labels, const std::filesystem::path& path);

}  // namespace pgm
