#include "pgm/model_file.hpp"

#include <cctype>
#include <numeric>

#include "pgm/format_error.hpp"
#include "pgm/uai_format.hpp"

namespace pgm {

ModelFormat model_format_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".uai") return ModelFormat::kUai;
  if (ext == ".fg") return ModelFormat::kFg;
  throw FormatError(path.string(), 0, "unknown model format '" + ext + "' (expected the extension .uai or .fg)");
}

LabelledGraph read_model(const std::filesystem::path& path) {
  if (model_format_of(path) == ModelFormat::kFg) return read_fg(path);
  LabelledGraph out;
  out.graph = read_uai(path).graph;
  out.labels.resize(static_cast<std::size_t>(out.graph.num_variables()));
  std::iota(out.labels.begin(), out.labels.end(), std::int64_t{0});
  return out;
}

void write_model(const FactorGraph& graph, std::span<const std::int64_t> labels, const std::filesystem::path& path) {
  if (model_format_of(path) == ModelFormat::kFg) {
    write_fg(graph, labels, path);
  } else {
    write_uai(graph, path);
  }
}

}  // namespace pgm
