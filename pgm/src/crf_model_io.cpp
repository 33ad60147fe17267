#include "pgm/crf_model_io.hpp"
#include "pgm/enum_names.hpp"
#include "pgm/output_file.hpp"
#include "pgm/training_objective.hpp"  // parse_objective_kind
#include "text_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>

namespace pgm {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "pgm-crf-model";
constexpr int kVersion = 1;
constexpr const char* kTop = "(top level)";

// An L2 strength; "no edges" (infinite l2_edge) is written as null.
json strength_json(double v) {
  if (std::isinf(v)) return nullptr;
  return v;
}

json selection_json(const SelectionResult& r) {
  const bool log_loss = r.score == SelectionScore::kLogLoss;
  json cands = json::array();
  for (const SelectionCandidate& c : r.candidates) {
    json cj{{"variant", c.variant},           {"l2_node", c.l2_node},      {"l2_edge", strength_json(c.l2_edge)},
            {"correct", c.correct},           {"total", c.total},          {"accuracy", c.accuracy()},
            {"fold_correct", c.fold_correct}, {"fold_total", c.fold_total}};
    if (log_loss) {
      cj["log_loss_sum"] = c.log_loss_sum;
      cj["fold_log_loss_sum"] = c.fold_log_loss_sum;
    }
    cands.push_back(std::move(cj));
  }
  json j{{"scheme", r.scheme}, {"folds", r.folds},   {"solver", r.solver},   {"rule", to_string(r.rule)},
         {"note", r.note},     {"chosen", r.chosen}, {"seconds", r.seconds}, {"candidates", cands}};
  if (r.rule == SelectionRule::kPreferDefault)
    j["default_strengths"] = json{{"l2_node", r.default_strengths.l2_node}, {"l2_edge", r.default_strengths.l2_edge}};
  j["score"] = to_string(r.score);
  if (log_loss) j["marginal_solver"] = r.marginal_solver;
  return j;
}

json standardization_json(const Standardization& s) {
  if (s.empty()) return nullptr;
  return json{{"mean", s.mean}, {"scale", s.scale}};
}

}  // namespace

std::string format_crf_model(const CrfModel& model, const std::optional<TrainingSummary>& training) {
  json doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  json nts = json::array();
  for (int t = 0; t < model.num_node_types(); ++t) {
    const NodeType& nt = model.node_type(t);
    json j;
    j["name"] = nt.name;
    j["classes"] = nt.classes;
    j["features"] = nt.features;
    j["bias"] = nt.bias;
    j["unary_mode"] = to_string(nt.unary_mode);
    j["confidence_floor"] = nt.confidence_floor;
    j["standardization"] = standardization_json(model.node_standardization(t));
    const Eigen::MatrixXd w = model.unary_weights(t);
    json rows = json::array();
    for (Eigen::Index l = 0; l < w.rows(); ++l) {
      json row = json::array();
      for (Eigen::Index f = 0; f < w.cols(); ++f) row.push_back(w(l, f));
      rows.push_back(row);
    }
    j["weights"] = rows;
    nts.push_back(j);
  }
  doc["node_types"] = nts;
  json ets = json::array();
  for (int e = 0; e < model.num_edge_types(); ++e) {
    const EdgeType& et = model.edge_type(e);
    json j;
    j["name"] = et.name;
    j["first"] = model.node_type(et.first).name;
    j["second"] = model.node_type(et.second).name;
    j["features"] = et.features;
    j["bias"] = et.bias;
    j["standardization"] = standardization_json(model.edge_standardization(e));
    json ws = json::array();
    for (int f = 0; f < et.num_effective_features(); ++f) {
      const WeightTie tie = et.tie(f);
      json wf;
      wf["feature"] = et.feature_name(f);
      wf["tie"] = to_string(tie.kind);
      if (tie.kind == TieKind::kTranspose) wf["of"] = et.feature_name(tie.source);
      const Eigen::MatrixXd m = model.pairwise_weights(e, f);
      json rows = json::array();
      for (Eigen::Index a = 0; a < m.rows(); ++a) {
        json row = json::array();
        for (Eigen::Index b = 0; b < m.cols(); ++b) row.push_back(m(a, b));
        rows.push_back(row);
      }
      wf["matrix"] = rows;
      ws.push_back(wf);
    }
    j["weights"] = ws;
    ets.push_back(j);
  }
  doc["edge_types"] = ets;
  if (training) {
    const TrainingSummary& s = *training;
    doc["training"] = json{{"objective", s.objective},
                           {"algorithm", s.algorithm},
                           {"termination", s.termination},
                           {"success", s.success},
                           {"iterations", s.iterations},
                           {"evaluations", s.evaluations},
                           {"initial_objective", s.initial_objective},
                           {"final_objective", s.final_objective},
                           {"gradient_norm", s.gradient_norm},
                           {"seconds", s.seconds},
                           {"num_graphs", s.num_graphs},
                           {"num_parameters", s.num_parameters},
                           {"l2_node", s.l2_node},
                           {"l2_edge", strength_json(s.l2_edge)},
                           {"class_weights", s.class_weights}};
    if (s.selection) doc["training"]["selection"] = selection_json(*s.selection);
  }
  return doc.dump(1) + "\n";
}

void write_crf_model(const std::filesystem::path& path, const CrfModel& model,
                     const std::optional<TrainingSummary>& training) {
  const std::string text = format_crf_model(model, training);
  write_output_file(path, [&](std::ostream& out) { out << text; });
}

namespace {

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw FormatError(source_, 0, field + ": " + what);
  }

  static std::string join(const std::string& field, const std::string& key) {
    return field == kTop ? key : field + "." + key;
  }
  const json& member(const json& obj, const std::string& field, const std::string& key) const {
    if (!obj.is_object()) fail(field, "expected an object");
    const auto it = obj.find(key);
    if (it == obj.end()) fail(join(field, key), "missing");
    return *it;
  }
  std::string string(const json& obj, const std::string& field, const std::string& key) const {
    const json& v = member(obj, field, key);
    if (!v.is_string()) fail(join(field, key), "expected a string");
    return v.get<std::string>();
  }
  bool boolean(const json& obj, const std::string& field, const std::string& key) const {
    const json& v = member(obj, field, key);
    if (!v.is_boolean()) fail(join(field, key), "expected true or false");
    return v.get<bool>();
  }
  double number(const json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(field, "expected a finite number");
    return x;
  }
  double number(const json& obj, const std::string& field, const std::string& key) const {
    return number(member(obj, field, key), join(field, key));
  }
  // An L2 strength: a finite number >= 0, or null for "no edges".
  double strength(const json& obj, const std::string& field, const std::string& key) const {
    const json& v = member(obj, field, key);
    if (v.is_null()) return kNoEdges;
    const double x = number(v, join(field, key));
    if (x < 0.0) fail(join(field, key), "expected a number >= 0 or null");
    return x;
  }
  SelectionResult selection(const json& j, const std::string& f) const {
    SelectionResult r;
    r.scheme = string(j, f, "scheme");
    r.folds = integer(j, f, "folds");
    r.solver = string(j, f, "solver");
    r.note = string(j, f, "note");
    r.chosen = integer(j, f, "chosen");
    r.seconds = number(j, f, "seconds");
    // "rule" and "score" are absent in files written before they were kept:
    // best and accuracy.
    if (j.contains("rule")) r.rule = parse_selection_rule(choice(j, f, "rule", selection_rule_names()));
    if (r.rule == SelectionRule::kPreferDefault) {
      const json& d = member(j, f, "default_strengths");
      r.default_strengths.l2_node = strength(d, f + ".default_strengths", "l2_node");
      r.default_strengths.l2_edge = strength(d, f + ".default_strengths", "l2_edge");
    }
    if (j.contains("score")) r.score = parse_selection_score(choice(j, f, "score", selection_score_names()));
    if (r.score == SelectionScore::kLogLoss) r.marginal_solver = string(j, f, "marginal_solver");
    const json& cs = member(j, f, "candidates");
    if (!cs.is_array()) fail(f + ".candidates", "expected an array");
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const std::string cf = f + ".candidates[" + std::to_string(k) + "]";
      SelectionCandidate c;
      c.variant = string(cs[k], cf, "variant");
      c.l2_node = strength(cs[k], cf, "l2_node");
      c.l2_edge = strength(cs[k], cf, "l2_edge");
      c.correct = integer(cs[k], cf, "correct");
      c.total = integer(cs[k], cf, "total");
      if (c.correct < 0 || c.total < c.correct) fail(cf, "expected 0 <= correct <= total");
      if (cs[k].contains("fold_correct") || cs[k].contains("fold_total")) {
        c.fold_correct = integers(cs[k], cf, "fold_correct");
        c.fold_total = integers(cs[k], cf, "fold_total");
        if (c.fold_correct.size() != c.fold_total.size())
          fail(cf, "expected fold_correct and fold_total of the same length");
        long sum_correct = 0;
        long sum_total = 0;
        for (std::size_t i = 0; i < c.fold_total.size(); ++i) {
          if (c.fold_correct[i] < 0 || c.fold_total[i] < c.fold_correct[i])
            fail(cf, "expected 0 <= fold_correct <= fold_total in every fold");
          sum_correct += c.fold_correct[i];
          sum_total += c.fold_total[i];
        }
        if (sum_correct != c.correct || sum_total != c.total)
          fail(cf, "expected fold_correct and fold_total to sum to correct and total");
      }
      if (r.score == SelectionScore::kLogLoss) {
        c.log_loss_sum = number(cs[k], cf, "log_loss_sum");
        const json& fl = member(cs[k], cf, "fold_log_loss_sum");
        c.fold_log_loss_sum = numbers(fl, cf + ".fold_log_loss_sum", c.fold_total.size());
        if (c.log_loss_sum < 0.0) fail(cf + ".log_loss_sum", "expected a number >= 0");
        for (double x : c.fold_log_loss_sum)
          if (x < 0.0) fail(cf + ".fold_log_loss_sum", "expected numbers >= 0");
      }
      r.candidates.push_back(c);
    }
    if (r.chosen < -1 || r.chosen >= static_cast<int>(r.candidates.size()))
      fail(f + ".chosen", "expected -1 or an index into candidates");
    return r;
  }
  int integer(const json& obj, const std::string& field, const std::string& key) const {
    const json& v = member(obj, field, key);
    if (!v.is_number_integer()) fail(join(field, key), "expected an integer");
    constexpr auto kMax = std::numeric_limits<int>::max();
    constexpr auto kMin = std::numeric_limits<int>::min();
    if (v.is_number_unsigned() ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(kMax)
                               : v.get<std::int64_t>() < kMin || v.get<std::int64_t>() > kMax) {
      fail(join(field, key),
           "integer " + v.dump() + " is outside [" + std::to_string(kMin) + ", " + std::to_string(kMax) + "]");
    }
    return v.get<int>();
  }
  // A string that must be one of `names`.
  std::string choice(const json& obj, const std::string& field, const std::string& key,
                     const std::vector<std::string_view>& names) const {
    const std::string v = string(obj, field, key);
    if (std::find(names.begin(), names.end(), v) == names.end())
      fail(join(field, key), "expected " + join_names(names, "\"") + ", found \"" + v + "\"");
    return v;
  }
  std::vector<int> integers(const json& obj, const std::string& field, const std::string& key) const {
    const json& v = member(obj, field, key);
    if (!v.is_array()) fail(join(field, key), "expected an array of integers");
    std::vector<int> out;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (!v[k].is_number_integer()) fail(join(field, key) + "[" + std::to_string(k) + "]", "expected an integer");
      const std::int64_t x = v[k].is_number_unsigned()
                                 ? static_cast<std::int64_t>(std::min<std::uint64_t>(
                                       v[k].get<std::uint64_t>(), std::numeric_limits<int>::max() + 1ULL))
                                 : v[k].get<std::int64_t>();
      if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
        fail(join(field, key) + "[" + std::to_string(k) + "]", "integer outside the range of int");
      out.push_back(static_cast<int>(x));
    }
    return out;
  }
  std::vector<std::string> strings(const json& obj, const std::string& field, const std::string& key) const {
    const json& v = member(obj, field, key);
    if (!v.is_array()) fail(join(field, key), "expected an array of strings");
    std::vector<std::string> out;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (!v[k].is_string()) fail(join(field, key) + "[" + std::to_string(k) + "]", "expected a string");
      out.push_back(v[k].get<std::string>());
    }
    return out;
  }
  std::vector<double> numbers(const json& v, const std::string& field, std::size_t expected) const {
    if (!v.is_array()) fail(field, "expected an array of numbers");
    if (v.size() != expected)
      fail(field, "expected " + std::to_string(expected) + " numbers, found " + std::to_string(v.size()));
    std::vector<double> out;
    for (std::size_t k = 0; k < v.size(); ++k) out.push_back(number(v[k], field + "[" + std::to_string(k) + "]"));
    return out;
  }
  Eigen::MatrixXd matrix(const json& v, const std::string& field, int rows, int cols) const {
    if (!v.is_array() || static_cast<int>(v.size()) != rows)
      fail(field, "expected an array of " + std::to_string(rows) + " rows");
    Eigen::MatrixXd m(rows, cols);
    for (int r = 0; r < rows; ++r) {
      const auto row = numbers(v[static_cast<std::size_t>(r)], field + "[" + std::to_string(r) + "]",
                               static_cast<std::size_t>(cols));
      for (int c = 0; c < cols; ++c) m(r, c) = row[static_cast<std::size_t>(c)];
    }
    return m;
  }
  Standardization standardization(const json& obj, const std::string& field, std::size_t nf) const {
    const json& v = member(obj, field, "standardization");
    if (v.is_null()) return {};
    const std::string f = field + ".standardization";
    Standardization s;
    s.mean = numbers(member(v, f, "mean"), f + ".mean", nf);
    s.scale = numbers(member(v, f, "scale"), f + ".scale", nf);
    for (std::size_t k = 0; k < nf; ++k)
      if (!(s.scale[k] > 0.0)) fail(f + ".scale[" + std::to_string(k) + "]", "expected a positive number");
    return s;
  }

  // Every weight is written out, one number each: a model claiming more
  // weights than its text could hold is rejected before they are sized.
  void check_weight_count(const std::vector<NodeType>& nts, const std::vector<EdgeType>& ets,
                          std::size_t text_size) const {
    const std::size_t limit = text_size / 2 + 1;
    std::size_t total = 0;
    auto add = [&](std::size_t a, std::size_t b, std::size_t c, const std::string& field) {
      std::size_t n = a;
      for (std::size_t x : {b, c}) {
        if (x != 0 && n > limit / x)
          n = limit + 1;
        else
          n *= x;
      }
      if (n > limit - std::min(total, limit)) {
        fail(field, "declares more weights than the " + std::to_string(text_size) + " bytes of the file can hold");
      }
      total += n;
    };
    for (std::size_t t = 0; t < nts.size(); ++t) {
      add(nts[t].classes.size(), static_cast<std::size_t>(nts[t].num_effective_features()), 1,
          "node_types[" + std::to_string(t) + "]");
    }
    for (std::size_t e = 0; e < ets.size(); ++e) {
      add(nts[static_cast<std::size_t>(ets[e].first)].classes.size(),
          nts[static_cast<std::size_t>(ets[e].second)].classes.size(),
          static_cast<std::size_t>(ets[e].num_effective_features()), "edge_types[" + std::to_string(e) + "]");
    }
  }

  CrfModelFile read(const std::string& text) {
    json doc;
    try {
      doc = json::parse(text);
    } catch (const json::exception& e) {  // also out_of_range: a number too large for a double
      throw FormatError(source_, 0, std::string("not valid JSON: ") + e.what());
    }
    if (!doc.is_object()) fail(kTop, "expected a JSON object");
    if (string(doc, kTop, "format") != kFormat) fail("format", std::string("expected \"") + kFormat + "\"");
    const int version = integer(doc, kTop, "version");
    if (version != kVersion)
      fail("version",
           "unsupported version " + std::to_string(version) + " (this reader knows " + std::to_string(kVersion) + ")");
    const json& jnts = member(doc, kTop, "node_types");
    const json& jets = member(doc, kTop, "edge_types");
    if (!jnts.is_array()) fail("node_types", "expected an array");
    if (!jets.is_array()) fail("edge_types", "expected an array");

    std::vector<NodeType> nts;
    for (std::size_t t = 0; t < jnts.size(); ++t) {
      const std::string f = "node_types[" + std::to_string(t) + "]";
      NodeType nt;
      nt.name = string(jnts[t], f, "name");
      nt.classes = strings(jnts[t], f, "classes");
      nt.features = strings(jnts[t], f, "features");
      nt.bias = boolean(jnts[t], f, "bias");
      try {
        nt.unary_mode = parse_unary_mode(string(jnts[t], f, "unary_mode"));
      } catch (const ModelError& e) {
        fail(f + ".unary_mode", e.what());
      }
      nt.confidence_floor = number(jnts[t], f, "confidence_floor");
      nts.push_back(std::move(nt));
    }
    auto node_index = [&](const std::string& name, const std::string& field) {
      for (std::size_t t = 0; t < nts.size(); ++t)
        if (nts[t].name == name) return static_cast<int>(t);
      fail(field, "unknown node type '" + name + "'");
    };
    std::vector<EdgeType> ets;
    for (std::size_t e = 0; e < jets.size(); ++e) {
      const std::string f = "edge_types[" + std::to_string(e) + "]";
      EdgeType et;
      et.name = string(jets[e], f, "name");
      et.first = node_index(string(jets[e], f, "first"), f + ".first");
      et.second = node_index(string(jets[e], f, "second"), f + ".second");
      et.features = strings(jets[e], f, "features");
      et.bias = boolean(jets[e], f, "bias");
      const json& ws = member(jets[e], f, "weights");
      const int nf = et.num_effective_features();
      if (!ws.is_array() || static_cast<int>(ws.size()) != nf)
        fail(f + ".weights", "expected an array with one entry per feature (" + std::to_string(nf) + ")");
      for (int k = 0; k < nf; ++k) {
        const std::string wf = f + ".weights[" + std::to_string(k) + "]";
        if (string(ws[static_cast<std::size_t>(k)], wf, "feature") != et.feature_name(k))
          fail(wf + ".feature", "expected \"" + et.feature_name(k) + "\"");
        WeightTie tie;
        try {
          tie.kind = parse_tie_kind(string(ws[static_cast<std::size_t>(k)], wf, "tie"));
        } catch (const ModelError& err) {
          fail(wf + ".tie", err.what());
        }
        if (tie.kind == TieKind::kTranspose) {
          const std::string of = string(ws[static_cast<std::size_t>(k)], wf, "of");
          for (int s = 0; s < nf; ++s)
            if (et.feature_name(s) == of) tie.source = s;
          if (tie.source < 0) fail(wf + ".of", "unknown feature '" + of + "'");
        }
        et.ties.push_back(tie);
      }
      ets.push_back(std::move(et));
    }

    check_weight_count(nts, ets, text.size());
    CrfModelFile out;
    try {
      out.model = CrfModel(nts, ets);
    } catch (const ModelError& e) {
      throw FormatError(source_, 0, e.what());
    }
    CrfModel& m = out.model;
    std::vector<double> w(static_cast<std::size_t>(m.num_parameters()), 0.0);
    // The edge types own disjoint parameters: one record of the slots set.
    std::vector<char> seen(w.size(), 0);
    for (int t = 0; t < m.num_node_types(); ++t) {
      const std::string f = "node_types[" + std::to_string(t) + "]";
      const NodeType& nt = m.node_type(t);
      const int nf = nt.num_effective_features();
      const Eigen::MatrixXd wm =
          matrix(member(jnts[static_cast<std::size_t>(t)], f, "weights"), f + ".weights", nt.num_classes(), nf);
      for (int l = 0; l < nt.num_classes(); ++l)
        for (int k = 0; k < nf; ++k) w[static_cast<std::size_t>(m.node_offset(t) + l * nf + k)] = wm(l, k);
      try {
        m.set_node_standardization(t, standardization(jnts[static_cast<std::size_t>(t)], f, nt.features.size()));
      } catch (const ModelError& e) {
        fail(f + ".standardization", e.what());
      }
    }
    for (int e = 0; e < m.num_edge_types(); ++e) {
      const std::string f = "edge_types[" + std::to_string(e) + "]";
      const EdgeType& et = m.edge_type(e);
      const int k1 = m.node_type(et.first).num_classes();
      const int k2 = m.node_type(et.second).num_classes();
      const int nf = et.num_effective_features();
      const auto idx = m.edge_parameter_index(e);
      const json& ws = jets[static_cast<std::size_t>(e)]["weights"];
      for (int k = 0; k < nf; ++k) {
        const std::string wf = f + ".weights[" + std::to_string(k) + "].matrix";
        const Eigen::MatrixXd mat = matrix(member(ws[static_cast<std::size_t>(k)], wf, "matrix"), wf, k1, k2);
        for (int a = 0; a < k1; ++a)
          for (int b = 0; b < k2; ++b) {
            const int p = idx[(static_cast<std::size_t>(a) + static_cast<std::size_t>(k1) * b) * nf + k];
            const std::string at = wf + "[" + std::to_string(a) + "][" + std::to_string(b) + "]";
            if (p < 0) {
              if (mat(a, b) != 0.0) fail(at, "must be 0 under a " + to_string(et.tie(k).kind) + " tie");
              continue;
            }
            auto& slot = w[static_cast<std::size_t>(p)];
            if (seen[static_cast<std::size_t>(p)] && slot != mat(a, b))
              fail(at, "breaks the " + to_string(et.tie(k).kind) + " tie of feature '" + et.feature_name(k) + "'");
            slot = mat(a, b);
            seen[static_cast<std::size_t>(p)] = 1;
          }
      }
      try {
        m.set_edge_standardization(e, standardization(jets[static_cast<std::size_t>(e)], f, et.features.size()));
      } catch (const ModelError& err) {
        fail(f + ".standardization", err.what());
      }
    }
    m.set_parameters(w);

    const auto it = doc.find("training");
    if (it != doc.end() && !it->is_null()) {
      const json& j = *it;
      const std::string f = "training";
      TrainingSummary s;
      s.algorithm = string(j, f, "algorithm");
      s.termination = string(j, f, "termination");
      s.success = boolean(j, f, "success");
      s.iterations = integer(j, f, "iterations");
      s.evaluations = integer(j, f, "evaluations");
      s.initial_objective = number(j, f, "initial_objective");
      s.final_objective = number(j, f, "final_objective");
      s.gradient_norm = number(j, f, "gradient_norm");
      s.seconds = number(j, f, "seconds");
      s.num_graphs = integer(j, f, "num_graphs");
      s.num_parameters = integer(j, f, "num_parameters");
      s.l2_node = number(j, f, "l2_node");
      s.l2_edge = strength(j, f, "l2_edge");
      s.class_weights = boolean(j, f, "class_weights");
      if (const auto o = j.find("objective"); o != j.end()) {
        s.objective = string(j, f, "objective");
        try {
          (void)parse_objective_kind(s.objective);
        } catch (const OptionsError& e) {
          fail(f + ".objective", e.what());
        }
      }
      if (const auto sel = j.find("selection"); sel != j.end() && !sel->is_null())
        s.selection = selection(*sel, f + ".selection");
      out.training = s;
    }
    return out;
  }

 private:
  std::string source_;
};

}  // namespace

CrfModelFile parse_crf_model(const std::string& text, const std::string& source) {
  return detail::with_file_errors(source, [&] { return Reader(source).read(text); });
}

CrfModelFile read_crf_model(const std::filesystem::path& path) {
  return parse_crf_model(detail::read_text_file(path), path.string());
}

}  // namespace pgm
