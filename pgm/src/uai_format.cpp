#include "pgm/uai_format.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>

#include "pgm/enum_names.hpp"
#include "pgm/format_error.hpp"
#include "pgm/output_file.hpp"
#include "text_io.hpp"

namespace pgm {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr std::int64_t kMaxCount = std::numeric_limits<std::int32_t>::max();
// log(DBL_MAX): the largest log-potential whose potential is a finite double.
const double kMaxLogPotential = std::log(std::numeric_limits<double>::max());

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

// Our linear index (first scope variable fastest) for each UAI linear index
// (last scope variable fastest), in UAI order.
std::vector<std::size_t> uai_to_internal(const std::vector<int>& cards) {
  std::size_t total = 1;
  for (int k : cards) total *= static_cast<std::size_t>(k);
  std::vector<std::size_t> strides(cards.size());
  std::size_t s = 1;
  for (std::size_t p = 0; p < cards.size(); ++p) {
    strides[p] = s;
    s *= static_cast<std::size_t>(cards[p]);
  }
  std::vector<std::size_t> map(total);
  std::vector<int> labels(cards.size(), 0);
  std::size_t internal = 0;
  for (std::size_t u = 0; u < total; ++u) {
    map[u] = internal;
    // Odometer with the last position fastest.
    for (std::size_t p = cards.size(); p-- > 0;) {
      if (++labels[p] < cards[p]) {
        internal += strides[p];
        break;
      }
      internal -= strides[p] * static_cast<std::size_t>(cards[p] - 1);
      labels[p] = 0;
    }
  }
  return map;
}

std::string format_value(double x, int precision) {
  if (precision <= 0) return detail::format_double(x);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, x);
  return buf;
}

}  // namespace

namespace {

UaiModel parse_uai_tokens(detail::TokenReader& r, const std::string& name) {
  UaiModel model;
  const std::string header = upper(r.next("MARKOV or BAYES"));
  if (header == "MARKOV") {
    model.type = UaiModelType::kMarkov;
  } else if (header == "BAYES") {
    model.type = UaiModelType::kBayes;
  } else {
    r.fail("expected MARKOV or BAYES, found '" + header + "'");
  }
  const auto n = r.next_int("the number of variables", 0, kMaxCount);
  for (std::int64_t v = 0; v < n; ++v) {
    const auto k = r.next_int("the cardinality of variable " + std::to_string(v), 1, kMaxCount);
    model.graph.add_variable(static_cast<int>(k));
  }
  const auto m = r.next_int("the number of factors", 0, kMaxCount);
  // Each factor takes at least two more tokens (its scope size and its
  // number of table entries): a larger count cannot be true, and sizing
  // the scopes by it would let a few bytes claim gigabytes.
  if (static_cast<std::size_t>(m) > r.remaining_tokens() / 2) {
    r.fail("the file declares " + std::to_string(m) + " factors but holds only " +
           std::to_string(r.remaining_tokens()) + " more tokens (at least 2 per factor)");
  }
  std::vector<std::vector<VarIndex>> scopes(static_cast<std::size_t>(m));
  std::vector<std::size_t> scope_lines(static_cast<std::size_t>(m));
  for (std::int64_t f = 0; f < m; ++f) {
    const std::string what = "the scope size of factor " + std::to_string(f);
    const auto k = r.next_int(what, 0, n);
    scope_lines[static_cast<std::size_t>(f)] = r.line();
    auto& scope = scopes[static_cast<std::size_t>(f)];
    for (std::int64_t p = 0; p < k; ++p) {
      const auto v = r.next_int("a variable of factor " + std::to_string(f), 0, n - 1);
      if (std::find(scope.begin(), scope.end(), static_cast<VarIndex>(v)) != scope.end()) {
        r.fail("factor " + std::to_string(f) + " lists variable " + std::to_string(v) + " twice");
      }
      scope.push_back(static_cast<VarIndex>(v));
    }
  }
  for (std::int64_t f = 0; f < m; ++f) {
    const auto& scope = scopes[static_cast<std::size_t>(f)];
    std::vector<int> cards;
    std::size_t expected = 1;
    for (VarIndex v : scope) {
      cards.push_back(model.graph.cardinality(v));
      expected *= static_cast<std::size_t>(cards.back());
      if (expected > (std::size_t{1} << 40)) {
        throw FormatError(name, scope_lines[static_cast<std::size_t>(f)],
                          "the table of factor " + std::to_string(f) + " would be too large");
      }
    }
    const std::string fname = "factor " + std::to_string(f);
    const auto count =
        r.next_int("the number of table entries of " + fname, 0, std::numeric_limits<std::int64_t>::max());
    if (static_cast<std::size_t>(count) != expected) {
      r.fail("expected " + std::to_string(expected) + " table entries for " + fname + ", found " +
             std::to_string(count));
    }
    std::vector<double> values;
    const std::string entry = "a table entry of " + fname;
    for (std::size_t u = 0; u < expected; ++u) {
      const double x = r.next_double(entry);
      if (x < 0.0) r.fail("table entry of " + fname + " is negative: " + detail::format_double(x));
      values.push_back(x);
    }
    const std::vector<std::size_t> map = uai_to_internal(cards);
    Eigen::ArrayXd log_table(static_cast<Eigen::Index>(expected));
    for (std::size_t u = 0; u < expected; ++u) {
      log_table[static_cast<Eigen::Index>(map[u])] = values[u] > 0.0 ? std::log(values[u]) : kNegInf;
    }
    try {
      model.graph.add_factor(scope, std::move(log_table));
    } catch (const ModelError& e) {
      r.fail(fname + ": " + e.what());
    }
  }
  if (!r.at_end()) {
    const auto extra = r.next("nothing");
    r.fail("unexpected " + detail::quoted(extra) + " after the last factor table");
  }
  return model;
}

}  // namespace

UaiModel parse_uai(std::istream& in, const std::string& name) {
  return detail::with_file_errors(name, [&] {
    detail::TokenReader r(in, name);
    return parse_uai_tokens(r, name);
  });
}

UaiModel read_uai(const std::filesystem::path& path) {
  const std::string name = path.string();
  return detail::with_file_errors(name, [&] {
    detail::TokenReader r = detail::TokenReader::from_file(path);
    return parse_uai_tokens(r, name);
  });
}

void write_uai(const FactorGraph& graph, std::ostream& out, const std::string& name, UaiModelType type) {
  out << (type == UaiModelType::kBayes ? "BAYES" : "MARKOV") << '\n';
  out << graph.num_variables() << '\n';
  for (int v = 0; v < graph.num_variables(); ++v) {
    out << (v > 0 ? " " : "") << graph.cardinality(v);
  }
  out << '\n' << graph.num_factors() << '\n';
  for (const Factor& f : graph.factors()) {
    out << f.arity();
    for (VarIndex v : f.scope()) out << ' ' << v;
    out << '\n';
  }
  for (int fi = 0; fi < graph.num_factors(); ++fi) {
    const Factor& f = graph.factor(fi);
    const std::vector<std::size_t> map = uai_to_internal(f.cardinalities());
    const std::size_t row = f.arity() > 0 ? static_cast<std::size_t>(f.cardinalities().back()) : 1;
    out << '\n' << f.size() << '\n';
    for (std::size_t u = 0; u < map.size(); ++u) {
      const double lp = f.log_table()[static_cast<Eigen::Index>(map[u])];
      if (lp > kMaxLogPotential) {
        throw FormatError(name, 0,
                          "factor " + std::to_string(fi) + " has log-potential " + detail::format_double(lp) +
                              ", whose potential is too large for a double");
      }
      out << (u % row == 0 ? "" : " ") << detail::format_double(std::exp(lp));
      if ((u + 1) % row == 0) out << '\n';
    }
  }
}

void write_uai(const FactorGraph& graph, const std::filesystem::path& path, UaiModelType type) {
  write_output_file(path, [&](std::ostream& out) { write_uai(graph, out, path.string(), type); });
}

namespace {

Evidence parse_evidence_tokens(detail::TokenReader& r, const std::string& name, const FactorGraph& graph) {
  const auto t = r.rest();
  Evidence evidence;
  if (t.empty()) return evidence;
  const detail::TokenList tokens(name, t, r.line());
  const auto first = tokens.get_int(0, "the number of observed variables", 0, kMaxCount);
  std::size_t i = 1;
  std::int64_t count = first;
  if (static_cast<std::size_t>(2 * first + 1) != t.size()) {
    std::int64_t second = -1;
    // second <= kMaxCount keeps the products below within 64 unsigned bits.
    if (t.size() >= 2 && detail::parse_int(t[1].text, second) && second >= 0 && second <= kMaxCount) {
      const auto per_sample = 2 * static_cast<std::uint64_t>(second) + 1;
      if (first == 1 && per_sample + 1 == t.size()) {
        count = second;  // the older form: a sample count of 1, then one sample
        i = 2;
      } else if (first > 1 && 1 + static_cast<std::uint64_t>(first) * per_sample == t.size()) {
        tokens.fail(
            0, "evidence files with " + std::to_string(first) + " samples are not supported (one sample expected)");
      }
    }
    if (i == 1) {
      tokens.fail(0, "expected " + std::to_string(2 * first) + " tokens after the count " + std::to_string(first) +
                         ", found " + std::to_string(t.size() - 1));
    }
  }
  std::vector<char> seen(static_cast<std::size_t>(graph.num_variables()), 0);
  for (std::int64_t k = 0; k < count; ++k, i += 2) {
    const auto v = tokens.get_int(i, "an observed variable", 0, graph.num_variables() - 1);
    const auto x = tokens.get_int(i + 1, "the observed label of variable " + std::to_string(v), 0,
                                  graph.cardinality(static_cast<VarIndex>(v)) - 1);
    if (seen[static_cast<std::size_t>(v)]) {
      tokens.fail(i, "variable " + std::to_string(v) + " is observed twice");
    }
    seen[static_cast<std::size_t>(v)] = 1;
    evidence.emplace_back(static_cast<VarIndex>(v), static_cast<int>(x));
  }
  return evidence;
}

}  // namespace

Evidence parse_uai_evidence(std::istream& in, const std::string& name, const FactorGraph& graph) {
  return detail::with_file_errors(name, [&] {
    detail::TokenReader r(in, name);
    return parse_evidence_tokens(r, name, graph);
  });
}

Evidence read_uai_evidence(const std::filesystem::path& path, const FactorGraph& graph) {
  const std::string name = path.string();
  return detail::with_file_errors(name, [&] {
    detail::TokenReader r = detail::TokenReader::from_file(path);
    return parse_evidence_tokens(r, name, graph);
  });
}

void write_uai_evidence(const Evidence& evidence, std::ostream& out) {
  out << evidence.size();
  for (const auto& [v, x] : evidence) out << ' ' << v << ' ' << x;
  out << '\n';
}

void write_uai_evidence(const Evidence& evidence, const std::filesystem::path& path) {
  write_output_file(path, [&](std::ostream& out) { write_uai_evidence(evidence, out); });
}

namespace {

constexpr EnumName<UaiTask> kUaiTaskNames[] = {
    {UaiTask::kMar, "MAR"}, {UaiTask::kPr, "PR"}, {UaiTask::kMap, "MAP"}, {UaiTask::kMap, "MPE", kAlias}};

}  // namespace

std::string to_string(UaiTask task) { return std::string(name_of(kUaiTaskNames, task, "MAR")); }

UaiTask parse_uai_task(std::string_view text) {
  // Case-insensitive: the names are matched in upper case, the message
  // quotes the text as given.
  if (const std::optional<UaiTask> task = find_name(kUaiTaskNames, upper(text))) return *task;
  throw std::invalid_argument(name_error_message(kUaiTaskNames, text, "task"));
}

namespace {

using Tokens = std::vector<detail::TokenReader::Token>;

// Whether tokens[from..] is exactly a 2014 MAR body.
bool is_mar_body(const Tokens& t, std::size_t from) {
  std::int64_t n = 0;
  if (from >= t.size() || !detail::parse_int(t[from].text, n) || n < 0) return false;
  std::size_t i = from + 1;
  for (std::int64_t v = 0; v < n; ++v) {
    std::int64_t k = 0;
    if (i >= t.size() || !detail::parse_int(t[i].text, k) || k < 1) return false;
    if (static_cast<std::uint64_t>(k) >= t.size() - i) return false;
    i += 1 + static_cast<std::size_t>(k);
    if (i > t.size()) return false;
  }
  return i == t.size();
}

bool is_map_body(const Tokens& t, std::size_t from) {
  std::int64_t n = 0;
  if (from >= t.size() || !detail::parse_int(t[from].text, n) || n < 0) return false;
  return t.size() - from == static_cast<std::size_t>(n) + 1;
}

bool is_one(const Tokens& t) {
  std::int64_t x = 0;
  return !t.empty() && detail::parse_int(t[0].text, x) && x == 1;
}

UaiSolution parse_solution_tokens(detail::TokenReader& r, const std::string& name, const FactorGraph* graph) {
  UaiSolution s;
  const std::string_view word = r.next("the task (MAR, PR or MAP)");
  try {
    s.task = parse_uai_task(word);
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  const std::size_t task_line = r.line();
  const Tokens t = r.rest();
  const detail::TokenList tokens(name, t, task_line);
  const std::int64_t n_expected = graph ? graph->num_variables() : kMaxCount;
  std::size_t i = 0;
  switch (s.task) {
    case UaiTask::kPr: {
      if (t.size() == 2 && is_one(t)) i = 1;
      const double x = tokens.get_double(i, "log10 of the partition function");
      if (x == std::numeric_limits<double>::infinity()) tokens.fail(i, "log10 Z is +infinity");
      s.log10_z = x;
      ++i;
      break;
    }
    case UaiTask::kMap: {
      if (!is_map_body(t, 0) && is_one(t) && is_map_body(t, 1)) i = 1;
      const auto n = tokens.get_int(i++, "the number of variables", graph ? n_expected : 0, n_expected);
      for (std::int64_t v = 0; v < n; ++v) {
        const std::int64_t hi = graph ? graph->cardinality(static_cast<VarIndex>(v)) - 1 : kMaxCount;
        s.assignment.push_back(
            static_cast<int>(tokens.get_int(i++, "the label of variable " + std::to_string(v), 0, hi)));
      }
      break;
    }
    case UaiTask::kMar: {
      if (!is_mar_body(t, 0) && is_one(t) && is_mar_body(t, 1)) i = 1;
      const auto n = tokens.get_int(i++, "the number of variables", graph ? n_expected : 0, n_expected);
      for (std::int64_t v = 0; v < n; ++v) {
        const std::string var = "variable " + std::to_string(v);
        const std::int64_t card = graph ? graph->cardinality(static_cast<VarIndex>(v)) : 0;
        const auto k = tokens.get_int(i++, "the cardinality of " + var, graph ? card : 1, graph ? card : kMaxCount);
        if (static_cast<std::size_t>(k) > t.size() - std::min(i, t.size())) {
          tokens.fail(i - 1, "the cardinality of " + var + " is " + std::to_string(k) + " but only " +
                                 std::to_string(t.size() - std::min(i, t.size())) + " tokens follow");
        }
        Eigen::ArrayXd p(static_cast<Eigen::Index>(k));
        for (std::int64_t a = 0; a < k; ++a) {
          const double x = tokens.get_double(i, "a marginal of " + var);
          if (!(x >= 0.0 && x <= 1.0)) {
            tokens.fail(i, "marginal of " + var + " is outside [0, 1]: " + std::string(t[i].text));
          }
          p[static_cast<Eigen::Index>(a)] = x;
          ++i;
        }
        s.marginals.push_back(std::move(p));
      }
      break;
    }
  }
  if (i < t.size()) tokens.fail(i, "unexpected " + detail::quoted(t[i].text) + " after the solution");
  return s;
}

}  // namespace

UaiSolution parse_uai_solution(std::istream& in, const std::string& name, const FactorGraph* graph) {
  return detail::with_file_errors(name, [&] {
    detail::TokenReader r(in, name);
    return parse_solution_tokens(r, name, graph);
  });
}

UaiSolution read_uai_solution(const std::filesystem::path& path, const FactorGraph* graph) {
  const std::string name = path.string();
  return detail::with_file_errors(name, [&] {
    detail::TokenReader r = detail::TokenReader::from_file(path);
    return parse_solution_tokens(r, name, graph);
  });
}

void write_uai_solution(const UaiSolution& solution, std::ostream& out, int precision) {
  out << to_string(solution.task) << '\n';
  switch (solution.task) {
    case UaiTask::kPr:
      out << (std::isinf(solution.log10_z) ? std::string(solution.log10_z < 0 ? "-inf" : "inf")
                                           : format_value(solution.log10_z, precision))
          << '\n';
      break;
    case UaiTask::kMap:
      out << solution.assignment.size();
      for (int x : solution.assignment) out << ' ' << x;
      out << '\n';
      break;
    case UaiTask::kMar:
      out << solution.marginals.size();
      for (const Eigen::ArrayXd& p : solution.marginals) {
        out << ' ' << p.size();
        for (Eigen::Index a = 0; a < p.size(); ++a) out << ' ' << format_value(p[a], precision);
      }
      out << '\n';
      break;
  }
}

void write_uai_solution(const UaiSolution& solution, const std::filesystem::path& path, int precision) {
  write_output_file(path, [&](std::ostream& out) { write_uai_solution(solution, out, precision); });
}

}  // namespace pgm
