#include "pgm/fg_format.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <unordered_map>
#include <unordered_set>

#include "pgm/format_error.hpp"
#include "pgm/output_file.hpp"
#include "text_io.hpp"

namespace pgm {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr std::int64_t kMaxCount = std::numeric_limits<std::int32_t>::max();
// The .fg format lists only non-zero entries, so a short file can declare a
// huge dense table; the tables of one model may hold at most this many
// entries in all (512 MiB of doubles).
constexpr std::size_t kMaxModelEntries = std::size_t{1} << 26;

struct RawFactor {
  std::vector<std::int64_t> labels;
  Eigen::ArrayXd log_table;
};

struct LabelInfo {
  int cardinality;
  std::size_t line;
};

LabelledGraph parse_fg_tokens(detail::TokenReader& r, const std::string& name) {
  const auto m = r.next_int("the number of factors", 0, kMaxCount);
  // Each factor takes at least two more tokens (its number of variables and
  // of non-zero entries): a larger count cannot be true.
  if (static_cast<std::size_t>(m) > r.remaining_tokens() / 2) {
    r.fail("the file declares " + std::to_string(m) + " factors but holds only " +
           std::to_string(r.remaining_tokens()) + " more tokens (at least 2 per factor)");
  }
  std::vector<RawFactor> raw(static_cast<std::size_t>(m));
  std::unordered_map<std::int64_t, LabelInfo> seen;
  std::size_t model_entries = 0;
  for (std::int64_t f = 0; f < m; ++f) {
    const std::string fname = "factor " + std::to_string(f);
    RawFactor& rf = raw[static_cast<std::size_t>(f)];
    const auto k = r.next_int("the number of variables of " + fname, 0, kMaxCount);
    for (std::int64_t p = 0; p < k; ++p) {
      const auto label = r.next_int("a variable label of " + fname, 0, std::numeric_limits<std::int64_t>::max());
      if (std::find(rf.labels.begin(), rf.labels.end(), label) != rf.labels.end()) {
        r.fail(fname + " lists variable " + std::to_string(label) + " twice");
      }
      rf.labels.push_back(label);
    }
    std::size_t size = 1;
    for (std::int64_t p = 0; p < k; ++p) {
      const std::int64_t label = rf.labels[static_cast<std::size_t>(p)];
      const auto card =
          static_cast<int>(r.next_int("the cardinality of variable " + std::to_string(label), 1, kMaxCount));
      const auto [it, inserted] = seen.try_emplace(label, LabelInfo{card, r.line()});
      if (!inserted && it->second.cardinality != card) {
        r.fail("variable " + std::to_string(label) + " has cardinality " + std::to_string(card) + " here but " +
               std::to_string(it->second.cardinality) + " at line " + std::to_string(it->second.line));
      }
      size *= static_cast<std::size_t>(card);
      if (size > kMaxModelEntries - model_entries) {
        r.fail("the table of " + fname + " would be too large: the tables of a model may hold at most " +
               std::to_string(kMaxModelEntries) + " entries in all");
      }
    }
    model_entries += size;
    const auto nnz = r.next_int("the number of non-zero entries of " + fname, 0, static_cast<std::int64_t>(size));
    rf.log_table = Eigen::ArrayXd::Constant(static_cast<Eigen::Index>(size), kNegInf);
    std::vector<char> listed(size, 0);
    const std::string index_what = "a table index of " + fname;
    const std::string value_what = "a potential of " + fname;
    for (std::int64_t e = 0; e < nnz; ++e) {
      const auto index = r.next_int(index_what, 0, static_cast<std::int64_t>(size) - 1);
      const double x = r.next_double(value_what);
      if (x < 0.0) r.fail("potential of " + fname + " is negative: " + detail::format_double(x));
      if (listed[static_cast<std::size_t>(index)]) {
        r.fail(fname + " lists index " + std::to_string(index) + " twice");
      }
      listed[static_cast<std::size_t>(index)] = 1;
      rf.log_table[static_cast<Eigen::Index>(index)] = x > 0.0 ? std::log(x) : kNegInf;
    }
  }
  if (!r.at_end()) {
    const auto extra = r.next("nothing");
    r.fail("unexpected " + detail::quoted(extra) + " after the last factor");
  }

  LabelledGraph out;
  out.labels.reserve(seen.size());
  for (const auto& [label, info] : seen) out.labels.push_back(label);
  std::sort(out.labels.begin(), out.labels.end());
  std::unordered_map<std::int64_t, VarIndex> index_of;
  for (std::size_t v = 0; v < out.labels.size(); ++v) {
    index_of.emplace(out.labels[v], static_cast<VarIndex>(v));
    out.graph.add_variable(seen.at(out.labels[v]).cardinality);
  }
  for (std::size_t f = 0; f < raw.size(); ++f) {
    std::vector<VarIndex> scope;
    for (std::int64_t label : raw[f].labels) scope.push_back(index_of.at(label));
    try {
      out.graph.add_factor(std::move(scope), std::move(raw[f].log_table));
    } catch (const ModelError& e) {
      throw FormatError(name, 0, "factor " + std::to_string(f) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace

LabelledGraph parse_fg(std::istream& in, const std::string& name) {
  return detail::with_file_errors(name, [&] {
    detail::TokenReader r(in, name, '#');
    return parse_fg_tokens(r, name);
  });
}

LabelledGraph read_fg(const std::filesystem::path& path) {
  const std::string name = path.string();
  return detail::with_file_errors(name, [&] {
    detail::TokenReader r = detail::TokenReader::from_file(path, '#');
    return parse_fg_tokens(r, name);
  });
}

void write_fg(const FactorGraph& graph, std::span<const std::int64_t> labels, std::ostream& out,
              const std::string& name) {
  const auto n = static_cast<std::size_t>(graph.num_variables());
  if (!labels.empty()) {
    if (labels.size() != n) {
      throw FormatError(name, 0,
                        std::to_string(labels.size()) + " variable labels for " + std::to_string(n) + " variables");
    }
    std::unordered_set<std::int64_t> distinct;
    for (std::int64_t l : labels) {
      if (l < 0 || !distinct.insert(l).second) {
        throw FormatError(name, 0, "variable label " + std::to_string(l) + " is negative or used twice");
      }
    }
  }
  auto label_of = [&](VarIndex v) {
    return labels.empty() ? static_cast<std::int64_t>(v) : labels[static_cast<std::size_t>(v)];
  };
  const double max_log = std::log(std::numeric_limits<double>::max());
  std::vector<VarIndex> isolated;
  for (VarIndex v = 0; v < graph.num_variables(); ++v) {
    if (graph.factors_of(v).empty()) isolated.push_back(v);
  }
  out << "# libDAI factor graph: " << n << " variables, " << graph.num_factors() + static_cast<int>(isolated.size())
      << " factors\n";
  out << graph.num_factors() + static_cast<int>(isolated.size()) << '\n';
  for (int fi = 0; fi < graph.num_factors(); ++fi) {
    const Factor& f = graph.factor(fi);
    out << '\n' << f.arity() << '\n';
    for (int p = 0; p < f.arity(); ++p) out << (p ? " " : "") << label_of(f.scope()[static_cast<std::size_t>(p)]);
    out << '\n';
    for (int p = 0; p < f.arity(); ++p) out << (p ? " " : "") << f.cardinalities()[static_cast<std::size_t>(p)];
    out << '\n';
    const Eigen::ArrayXd& t = f.log_table();
    out << (t > kNegInf).count() << '\n';
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      if (t[k] == kNegInf) continue;
      if (t[k] > max_log) {
        throw FormatError(name, 0,
                          "factor " + std::to_string(fi) + " has log-potential " + detail::format_double(t[k]) +
                              ", whose potential is too large for a double");
      }
      out << k << ' ' << detail::format_double(std::exp(t[k])) << '\n';
    }
  }
  for (VarIndex v : isolated) {
    const int k = graph.cardinality(v);
    out << "\n1\n" << label_of(v) << '\n' << k << '\n' << k << '\n';
    for (int a = 0; a < k; ++a) out << a << " 1\n";
  }
}

void write_fg(const FactorGraph& graph, std::span<const std::int64_t> labels, const std::filesystem::path& path) {
  write_output_file(path, [&](std::ostream& out) { write_fg(graph, labels, out, path.string()); });
}

}  // namespace pgm
