#include "pgm/crf_dataset.hpp"
#include "pgm/output_file.hpp"
#include "text_io.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

namespace pgm {

namespace {

constexpr std::string_view kUnlabelledToken = "?";

}  // namespace

void validate(const CrfModel& model, const LabelledCrfGraph& g, UnlabelledNodes unlabelled) {
  validate(model, g.graph);
  if (g.labels.size() != g.graph.nodes.size())
    throw ModelError(std::to_string(g.labels.size()) + " labels for " + std::to_string(g.graph.nodes.size()) +
                     " nodes");
  for (std::size_t i = 0; i < g.labels.size(); ++i) {
    if (g.labels[i] == kUnlabelled) {
      if (unlabelled == UnlabelledNodes::kAccept) continue;
      throw ModelError("node " + std::to_string(i) + " has no class ('?'); every node needs a label here");
    }
    const int k = model.node_type(g.graph.nodes[i].type).num_classes();
    if (g.labels[i] < 0 || g.labels[i] >= k)
      throw ModelError("node " + std::to_string(i) + ": label " + std::to_string(g.labels[i]) + " out of range [0, " +
                       std::to_string(k) + ")");
  }
}

std::size_t count_unlabelled(std::span<const LabelledCrfGraph> graphs) {
  std::size_t n = 0;
  for (const LabelledCrfGraph& g : graphs)
    n += static_cast<std::size_t>(std::count(g.labels.begin(), g.labels.end(), kUnlabelled));
  return n;
}

void require_labelled(std::span<const LabelledCrfGraph> graphs, const std::string& what) {
  for (std::size_t g = 0; g < graphs.size(); ++g) {
    const auto& labels = graphs[g].labels;
    const auto it = std::find(labels.begin(), labels.end(), kUnlabelled);
    if (it != labels.end())
      throw ModelError(what + ": graph " + std::to_string(g) + " (group '" + graphs[g].group + "'), node " +
                       std::to_string(it - labels.begin()) + " has no class ('?'); training needs every node labelled");
  }
}

namespace {

constexpr std::string_view kMagic = "pgm-crf-dataset";
constexpr int kVersion = 1;

std::vector<std::string_view> tokenize(std::string_view line) {
  std::vector<std::string_view> out;
  const auto hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  std::size_t p = 0;
  while (p < line.size()) {
    while (p < line.size() && (line[p] == ' ' || line[p] == '\t' || line[p] == '\r')) ++p;
    std::size_t q = p;
    while (q < line.size() && !(line[q] == ' ' || line[q] == '\t' || line[q] == '\r')) ++q;
    if (q > p) out.push_back(line.substr(p, q - p));
    p = q;
  }
  return out;
}

class Parser {
 public:
  Parser(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(source_, static_cast<std::size_t>(line_), what);
  }

  double number(std::string_view tok, const char* what) const {
    double x = 0.0;
    const char* b = tok.data();
    const char* e = tok.data() + tok.size();
    if (!tok.empty() && *b == '+') ++b;
    const auto [ptr, ec] = std::from_chars(b, e, x);
    if (ec != std::errc() || ptr != e)
      fail(std::string("expected a number for ") + what + ", found '" + std::string(tok) + "'");
    if (!std::isfinite(x)) fail(std::string(what) + " is not finite: '" + std::string(tok) + "'");
    return x;
  }

  int integer(std::string_view tok, const char* what) const {
    int x = 0;
    const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), x);
    if (ec != std::errc() || ptr != tok.data() + tok.size())
      fail(std::string("expected an integer for ") + what + ", found '" + std::string(tok) + "'");
    return x;
  }

  CrfDataset parse(const std::string& text) {
    CrfDataset ds;
    bool have_magic = false;
    LabelledCrfGraph* current = nullptr;
    std::size_t pos = 0;
    line_ = 0;
    while (pos <= text.size()) {
      std::size_t nl = text.find('\n', pos);
      if (nl == std::string::npos) nl = text.size();
      std::string_view line(text.data() + pos, nl - pos);
      pos = nl + 1;
      ++line_;
      const auto tok = tokenize(line);
      if (tok.empty()) continue;
      if (!have_magic) {
        if (tok[0] != kMagic)
          fail("expected the header '" + std::string(kMagic) + " " + std::to_string(kVersion) + "'");
        if (tok.size() != 2 || integer(tok[1], "the format version") != kVersion)
          fail("unsupported dataset format version (this reader knows version " + std::to_string(kVersion) + ")");
        have_magic = true;
        continue;
      }
      const std::string_view kw = tok[0];
      if (kw == "node_type") {
        if (!ds.graphs.empty()) fail("node_type after the first graph");
        node_type(tok, ds.schema);
      } else if (kw == "edge_type") {
        if (!ds.graphs.empty()) fail("edge_type after the first graph");
        edge_type(tok, ds.schema);
      } else if (kw == "graph") {
        if (ds.schema.node_types.empty()) fail("graph before any node_type");
        if (tok.size() != 2) fail("expected 'graph GROUP'");
        ds.graphs.emplace_back();
        current = &ds.graphs.back();
        current->group = std::string(tok[1]);
      } else if (kw == "node") {
        if (current == nullptr) fail("node before the first 'graph' line");
        node(tok, ds.schema, *current);
      } else if (kw == "edge") {
        if (current == nullptr) fail("edge before the first 'graph' line");
        edge(tok, ds.schema, *current);
      } else {
        fail("unknown record '" + std::string(kw) + "' (expected node_type, edge_type, graph, node or edge)");
      }
    }
    if (!have_magic)
      fail("empty file: expected the header '" + std::string(kMagic) + " " + std::to_string(kVersion) + "'");
    return ds;
  }

 private:
  static int find(const std::vector<NodeType>& v, std::string_view name) {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (v[k].name == name) return static_cast<int>(k);
    return -1;
  }
  static int find(const std::vector<EdgeType>& v, std::string_view name) {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (v[k].name == name) return static_cast<int>(k);
    return -1;
  }

  void node_type(const std::vector<std::string_view>& tok, CrfSchema& s) const {
    // node_type NAME classes C... features F...
    if (tok.size() < 4 || tok[2] != "classes") fail("expected 'node_type NAME classes C1 ... features F1 ...'");
    NodeType nt;
    nt.name = std::string(tok[1]);
    if (find(s.node_types, nt.name) >= 0) fail("node type '" + nt.name + "' declared twice");
    std::size_t k = 3;
    for (; k < tok.size() && tok[k] != "features"; ++k) {
      if (tok[k] == kUnlabelledToken)
        fail("node type '" + nt.name + "': '?' is not a class name (it marks a node without a class)");
      nt.classes.emplace_back(tok[k]);
    }
    if (k == tok.size()) fail("node type '" + nt.name + "': missing 'features' (it may list no names)");
    if (nt.classes.empty()) fail("node type '" + nt.name + "' has no classes");
    for (++k; k < tok.size(); ++k) nt.features.emplace_back(tok[k]);
    for (std::size_t a = 0; a < nt.classes.size(); ++a)
      for (std::size_t b = a + 1; b < nt.classes.size(); ++b)
        if (nt.classes[a] == nt.classes[b])
          fail("node type '" + nt.name + "': class '" + nt.classes[a] + "' listed twice");
    s.node_types.push_back(std::move(nt));
  }

  void edge_type(const std::vector<std::string_view>& tok, CrfSchema& s) const {
    // edge_type NAME FIRST SECOND features G...
    if (tok.size() < 5 || tok[4] != "features")
      fail("expected 'edge_type NAME FIRST_NODE_TYPE SECOND_NODE_TYPE features G1 ...'");
    EdgeType et;
    et.name = std::string(tok[1]);
    if (find(s.edge_types, et.name) >= 0) fail("edge type '" + et.name + "' declared twice");
    et.first = find(s.node_types, tok[2]);
    et.second = find(s.node_types, tok[3]);
    if (et.first < 0) fail("edge type '" + et.name + "': unknown node type '" + std::string(tok[2]) + "'");
    if (et.second < 0) fail("edge type '" + et.name + "': unknown node type '" + std::string(tok[3]) + "'");
    for (std::size_t k = 5; k < tok.size(); ++k) et.features.emplace_back(tok[k]);
    s.edge_types.push_back(std::move(et));
  }

  void node(const std::vector<std::string_view>& tok, const CrfSchema& s, LabelledCrfGraph& g) const {
    // node TYPE LABEL x1 ... xF [confidence c1 ... cK]
    if (tok.size() < 3) fail("expected 'node TYPE LABEL features... [confidence c...]'");
    const int t = find(s.node_types, tok[1]);
    if (t < 0) fail("unknown node type '" + std::string(tok[1]) + "'");
    const NodeType& nt = s.node_types[static_cast<std::size_t>(t)];
    int label = kUnlabelled;
    for (std::size_t c = 0; c < nt.classes.size(); ++c)
      if (nt.classes[c] == tok[2]) label = static_cast<int>(c);
    if (label == kUnlabelled && tok[2] != kUnlabelledToken)
      fail("unknown class '" + std::string(tok[2]) + "' for node type '" + nt.name + "' (or '?' for no class)");
    CrfNode n;
    n.type = t;
    std::size_t k = 3;
    for (; k < tok.size() && tok[k] != "confidence"; ++k) n.features.push_back(number(tok[k], "a node feature"));
    if (n.features.size() != nt.features.size())
      fail("node has " + std::to_string(n.features.size()) + " features, node type '" + nt.name + "' declares " +
           std::to_string(nt.features.size()));
    if (k < tok.size()) {
      for (++k; k < tok.size(); ++k) {
        const double c = number(tok[k], "a confidence");
        if (c < 0.0) fail("negative confidence '" + std::string(tok[k]) + "'");
        n.confidence.push_back(c);
      }
      if (n.confidence.size() != nt.classes.size())
        fail("node has " + std::to_string(n.confidence.size()) + " confidences, node type '" + nt.name + "' has " +
             std::to_string(nt.classes.size()) + " classes");
    }
    g.graph.nodes.push_back(std::move(n));
    g.labels.push_back(label);
  }

  void edge(const std::vector<std::string_view>& tok, const CrfSchema& s, LabelledCrfGraph& g) const {
    // edge I J TYPE g1 ... gG
    if (tok.size() < 4) fail("expected 'edge FIRST SECOND TYPE features...'");
    CrfEdge e;
    e.first = integer(tok[1], "the first endpoint");
    e.second = integer(tok[2], "the second endpoint");
    const int n = static_cast<int>(g.graph.nodes.size());
    if (e.first < 0 || e.first >= n || e.second < 0 || e.second >= n)
      fail("edge endpoint out of range: the graph has " + std::to_string(n) +
           " nodes so far (nodes come before their edges)");
    if (e.first == e.second) fail("edge from node " + std::to_string(e.first) + " to itself");
    e.type = find(s.edge_types, tok[3]);
    if (e.type < 0) fail("unknown edge type '" + std::string(tok[3]) + "'");
    const EdgeType& et = s.edge_types[static_cast<std::size_t>(e.type)];
    if (g.graph.nodes[static_cast<std::size_t>(e.first)].type != et.first ||
        g.graph.nodes[static_cast<std::size_t>(e.second)].type != et.second)
      fail("endpoint node types do not match edge type '" + et.name + "'");
    for (std::size_t k = 4; k < tok.size(); ++k) e.features.push_back(number(tok[k], "an edge feature"));
    if (e.features.size() != et.features.size())
      fail("edge has " + std::to_string(e.features.size()) + " features, edge type '" + et.name + "' declares " +
           std::to_string(et.features.size()));
    g.graph.edges.push_back(std::move(e));
  }

  std::string source_;
  std::size_t line_ = 0;
};

void put_number(std::string& out, double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, ptr);
}

void check_name(const std::string& name, const std::string& what) {
  if (name.empty() || name.find_first_of(" \t\r\n#") != std::string::npos)
    throw FormatError("<dataset>", 0,
                      "cannot write " + what + " '" + name + "': names must be non-empty without whitespace or '#'");
}

}  // namespace

CrfDataset parse_crf_dataset(const std::string& text, const std::string& source) {
  return detail::with_file_errors(source, [&] { return Parser(source).parse(text); });
}

CrfDataset read_crf_dataset(const std::filesystem::path& path) {
  return parse_crf_dataset(detail::read_text_file(path), path.string());
}

std::string format_crf_dataset(const CrfDataset& ds) {
  std::string out;
  out += std::string(kMagic) + " " + std::to_string(kVersion) + "\n";
  for (const NodeType& nt : ds.schema.node_types) {
    check_name(nt.name, "node type");
    out += "node_type " + nt.name + " classes";
    for (const auto& c : nt.classes) {
      check_name(c, "class");
      if (c == kUnlabelledToken)
        throw FormatError("<dataset>", 0,
                          "cannot write class '?' of node type '" + nt.name + "': '?' marks a node without a class");
      out += " " + c;
    }
    out += " features";
    for (const auto& f : nt.features) {
      check_name(f, "feature");
      out += " " + f;
    }
    out += "\n";
  }
  const int nnt = static_cast<int>(ds.schema.node_types.size());
  for (const EdgeType& et : ds.schema.edge_types) {
    check_name(et.name, "edge type");
    if (et.first < 0 || et.first >= nnt || et.second < 0 || et.second >= nnt)
      throw FormatError("<dataset>", 0, "cannot write edge type '" + et.name + "': endpoint node type out of range");
    out += "edge_type " + et.name + " " + ds.schema.node_types[static_cast<std::size_t>(et.first)].name + " " +
           ds.schema.node_types[static_cast<std::size_t>(et.second)].name + " features";
    for (const auto& f : et.features) {
      check_name(f, "feature");
      out += " " + f;
    }
    out += "\n";
  }
  for (const LabelledCrfGraph& g : ds.graphs) {
    check_name(g.group, "group");
    out += "graph " + g.group + "\n";
    for (std::size_t i = 0; i < g.graph.nodes.size(); ++i) {
      const CrfNode& n = g.graph.nodes[i];
      if (n.type < 0 || n.type >= nnt)
        throw FormatError("<dataset>", 0, "cannot write node " + std::to_string(i) + ": bad type");
      const NodeType& nt = ds.schema.node_types[static_cast<std::size_t>(n.type)];
      if (i >= g.labels.size())
        throw FormatError("<dataset>", 0, "cannot write node " + std::to_string(i) + ": no label");
      const int y = g.labels[i];
      if (y != kUnlabelled && (y < 0 || y >= nt.num_classes()))
        throw FormatError("<dataset>", 0, "cannot write node " + std::to_string(i) + ": bad label");
      out += "node " + nt.name + " ";
      out += y == kUnlabelled ? std::string(kUnlabelledToken) : nt.classes[static_cast<std::size_t>(y)];
      for (double x : n.features) {
        out += ' ';
        put_number(out, x);
      }
      if (!n.confidence.empty()) {
        out += " confidence";
        for (double x : n.confidence) {
          out += ' ';
          put_number(out, x);
        }
      }
      out += '\n';
    }
    for (const CrfEdge& e : g.graph.edges) {
      if (e.type < 0 || e.type >= static_cast<int>(ds.schema.edge_types.size()))
        throw FormatError("<dataset>", 0, "cannot write an edge: bad edge type");
      out += "edge " + std::to_string(e.first) + " " + std::to_string(e.second) + " " +
             ds.schema.edge_types[static_cast<std::size_t>(e.type)].name;
      for (double x : e.features) {
        out += ' ';
        put_number(out, x);
      }
      out += '\n';
    }
  }
  return out;
}

void write_crf_dataset(const std::filesystem::path& path, const CrfDataset& dataset) {
  const std::string text = format_crf_dataset(dataset);
  write_output_file(path, [&](std::ostream& out) { out << text; });
}

std::vector<LabelledCrfGraph> drop_edges(std::span<const LabelledCrfGraph> graphs) {
  std::vector<LabelledCrfGraph> out(graphs.begin(), graphs.end());
  for (LabelledCrfGraph& g : out) g.graph.edges.clear();
  return out;
}

std::vector<LabelledCrfGraph> to_model_types(const CrfDataset& ds, const CrfModel& model, std::size_t* dropped_edges) {
  std::vector<int> node_map;
  for (const NodeType& nt : ds.schema.node_types) {
    const int t = model.find_node_type(nt.name);
    if (t < 0) throw ModelError("the model has no node type '" + nt.name + "' (the dataset's)");
    const NodeType& mt = model.node_type(t);
    if (mt.classes != nt.classes)
      throw ModelError("node type '" + nt.name + "': the dataset's classes differ from the model's");
    if (mt.features != nt.features)
      throw ModelError("node type '" + nt.name + "': the dataset's feature names differ from the model's");
    node_map.push_back(t);
  }
  std::vector<int> edge_map;
  for (const EdgeType& et : ds.schema.edge_types) {
    const int e = model.find_edge_type(et.name);
    if (e >= 0) {
      const EdgeType& me = model.edge_type(e);
      if (me.first != node_map[static_cast<std::size_t>(et.first)] ||
          me.second != node_map[static_cast<std::size_t>(et.second)])
        throw ModelError("edge type '" + et.name + "': the dataset's endpoint node types differ from the model's");
      if (me.features != et.features)
        throw ModelError("edge type '" + et.name + "': the dataset's feature names differ from the model's");
    }
    edge_map.push_back(e);
  }
  std::size_t dropped = 0;
  std::vector<LabelledCrfGraph> out = ds.graphs;
  for (LabelledCrfGraph& g : out) {
    for (CrfNode& n : g.graph.nodes) n.type = node_map[static_cast<std::size_t>(n.type)];
    std::vector<CrfEdge> kept;
    kept.reserve(g.graph.edges.size());
    for (CrfEdge& e : g.graph.edges) {
      const int m = edge_map[static_cast<std::size_t>(e.type)];
      if (m < 0) {
        ++dropped;
        continue;
      }
      e.type = m;
      kept.push_back(std::move(e));
    }
    g.graph.edges = std::move(kept);
  }
  if (dropped_edges != nullptr) *dropped_edges = dropped;
  return out;
}

namespace {

// Welford's running mean and sum of squared deviations, per feature: stable
// for features with a large offset.
struct RunningMoments {
  std::vector<double> mean;
  std::vector<double> m2;
  double count = 0.0;

  explicit RunningMoments(std::size_t nf) : mean(nf, 0.0), m2(nf, 0.0) {}
  void add(const std::vector<double>& x) {
    count += 1.0;
    for (std::size_t f = 0; f < mean.size(); ++f) {
      const double d = x[f] - mean[f];
      mean[f] += d / count;
      m2[f] += d * (x[f] - mean[f]);
    }
  }
  Standardization result() const {
    Standardization s;
    s.mean.assign(mean.size(), 0.0);
    s.scale.assign(mean.size(), 1.0);
    if (count <= 0.0) return s;
    for (std::size_t f = 0; f < mean.size(); ++f) {
      const double sd = std::sqrt(m2[f] / count);
      if (std::isfinite(sd) && sd > 1e-12 * std::max(1.0, std::abs(mean[f]))) {
        s.mean[f] = mean[f];
        s.scale[f] = sd;
      }
    }
    return s;
  }
};

}  // namespace

void fit_standardization(CrfModel& model, std::span<const LabelledCrfGraph> graphs) {
  for (int t = 0; t < model.num_node_types(); ++t) {
    RunningMoments m(model.node_type(t).features.size());
    for (const LabelledCrfGraph& g : graphs)
      for (const CrfNode& n : g.graph.nodes)
        if (n.type == t && n.features.size() == m.mean.size()) m.add(n.features);
    model.set_node_standardization(t, m.result());
  }
  for (int e = 0; e < model.num_edge_types(); ++e) {
    RunningMoments m(model.edge_type(e).features.size());
    for (const LabelledCrfGraph& g : graphs)
      for (const CrfEdge& ed : g.graph.edges)
        if (ed.type == e && ed.features.size() == m.mean.size()) m.add(ed.features);
    model.set_edge_standardization(e, m.result());
  }
}

}  // namespace pgm
