// pgm predict MODEL DATASET: the class a trained CRF gives every node of every
// scene graph (labelled or not), with the marginals of a marginal method, as
// JSON or CSV.
#include <charconv>
#include <iostream>
#include <memory>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_main.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "method_table.hpp"
#include "pgm/crf_model_io.hpp"
#include "pgm/crf_pipeline.hpp"
#include "pgm/output_file.hpp"

namespace pgm_app {

namespace {

std::string shortest(double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, ptr);
}

// RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

nlohmann::ordered_json to_json(const std::string& model_path, const std::string& dataset_path,
                               const std::string& method, const std::string& marginals_method,
                               const pgm::CrfModel& model, const std::vector<pgm::LabelledCrfGraph>& graphs,
                               const std::vector<pgm::CrfGraphPrediction>& pred) {
  nlohmann::ordered_json doc = json_output::document("pgm-predict", 1);
  doc["model"] = model_path;
  doc["dataset"] = dataset_path;
  doc["method"] = method;
  doc["marginals_method"] =
      marginals_method.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(marginals_method);
  nlohmann::ordered_json jgraphs = nlohmann::ordered_json::array();
  for (std::size_t g = 0; g < graphs.size(); ++g) {
    nlohmann::ordered_json jg;
    jg["index"] = g;
    jg["group"] = graphs[g].group;
    jg["energy"] = pred[g].energy;
    nlohmann::ordered_json jnodes = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < graphs[g].graph.nodes.size(); ++i) {
      const pgm::NodeType& nt = model.node_type(graphs[g].graph.nodes[i].type);
      const pgm::CrfGraphPrediction& p = pred[g];
      const int truth = graphs[g].labels[i];
      nlohmann::ordered_json jn;
      jn["node"] = i;
      jn["type"] = nt.name;
      jn["class"] = nt.classes[static_cast<std::size_t>(p.labels[i])];
      jn["truth"] = truth == pgm::kUnlabelled ? nlohmann::ordered_json(nullptr)
                                              : nlohmann::ordered_json(nt.classes[static_cast<std::size_t>(truth)]);
      if (!p.marginals.empty()) {
        nlohmann::ordered_json jm = nlohmann::ordered_json::object();
        for (std::size_t c = 0; c < nt.classes.size(); ++c)
          jm[nt.classes[c]] = p.marginals[i](static_cast<Eigen::Index>(c));
        jn["marginals"] = std::move(jm);
      } else {
        jn["marginals"] = nullptr;
      }
      jnodes.push_back(std::move(jn));
    }
    jg["nodes"] = std::move(jnodes);
    jgraphs.push_back(std::move(jg));
  }
  doc["graphs"] = std::move(jgraphs);
  return doc;
}

void write_csv(std::ostream& out, const pgm::CrfModel& model, const std::vector<pgm::LabelledCrfGraph>& graphs,
               const std::vector<pgm::CrfGraphPrediction>& pred, bool with_marginals) {
  // One marginal column per class of every node type, in model order; a node
  // leaves the columns of the other node types empty.
  const bool qualify = model.num_node_types() > 1;
  std::vector<std::size_t> first_column;
  std::size_t columns = 0;
  out << "graph,group,node,type,class,truth";
  for (const pgm::NodeType& nt : model.node_types()) {
    first_column.push_back(columns);
    columns += nt.classes.size();
    if (!with_marginals) continue;
    for (const std::string& c : nt.classes) out << ',' << csv_field("p(" + (qualify ? nt.name + "/" : "") + c + ")");
  }
  out << '\n';
  for (std::size_t g = 0; g < graphs.size(); ++g) {
    for (std::size_t i = 0; i < graphs[g].graph.nodes.size(); ++i) {
      const int t = graphs[g].graph.nodes[i].type;
      const pgm::NodeType& nt = model.node_type(t);
      const pgm::CrfGraphPrediction& p = pred[g];
      const int truth = graphs[g].labels[i];
      out << g << ',' << csv_field(graphs[g].group) << ',' << i << ',' << csv_field(nt.name) << ','
          << csv_field(nt.classes[static_cast<std::size_t>(p.labels[i])]) << ','
          << (truth == pgm::kUnlabelled ? std::string() : csv_field(nt.classes[static_cast<std::size_t>(truth)]));
      if (with_marginals) {
        const std::size_t begin = first_column[static_cast<std::size_t>(t)];
        for (std::size_t k = 0; k < columns; ++k) {
          out << ',';
          if (k >= begin && k < begin + nt.classes.size())
            out << shortest(p.marginals[i](static_cast<Eigen::Index>(k - begin)));
        }
      }
      out << '\n';
    }
  }
}

}  // namespace

void add_predict_command(CLI::App& app) {
  struct Args {
    std::string model;
    std::string dataset;
    std::string method = "icm";
    std::string marginals;
    std::vector<std::string> params;
    std::string format = "json";
    std::string out = "-";
    std::string json;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "predict", "Classify the nodes of scene graphs with a trained CRF (classes and marginals as JSON or CSV)");
  cmd->add_option("MODEL", args->model, "Model file written by pgm train")->required();
  cmd->add_option("DATASET", args->dataset, "Scene graphs (pgm-crf-dataset file; classes may be '?')")->required();
  cmd->add_option("--method,-m", args->method, "MAP inference method giving each node's class")->capture_default_str();
  cmd->add_option("--marginals", args->marginals,
                  "Marginal method for the per-class marginals, or none (default: --method when it computes "
                  "marginals, else none)");
  cmd->add_option("--param", args->params,
                  "Method parameter KEY=VALUE (both methods) or METHOD:KEY=VALUE (one method); repeatable");
  cmd->add_option("--format", args->format, "json or csv")
      ->capture_default_str()
      ->check(CLI::IsMember({"json", "csv"}));
  cmd->add_option("--out,-o", args->out, "Output file ('-': stdout)")->capture_default_str();
  cmd->add_option("--json", args->json,
                  "Also write the predictions as JSON (format pgm-predict) to this file, whatever --format says "
                  "('-': stdout, then --out must name a file)");
  cmd->add_flag("--quiet,-q", args->quiet, "No summary on stderr");
  cmd->callback([args]() {
    pgm::ensure_not_an_input(args->out, {args->model, args->dataset});
    if (!args->json.empty()) {
      if (args->json == "-" && args->out == "-") {
        throw cli_main::UsageError("--json -: the predictions already go to stdout; give --out FILE");
      }
      if (args->json != "-") pgm::ensure_not_an_input(args->json, {args->model, args->dataset});
    }
    const pgm::CrfPredictor predictor(pgm::CrfPredictOptions{args->method, args->marginals, args->params});
    const pgm::CrfModelFile mf = pgm::read_crf_model(args->model);
    const pgm::CrfDataset ds = pgm::read_crf_dataset(args->dataset);
    std::size_t dropped = 0;
    const std::vector<pgm::LabelledCrfGraph> graphs = pgm::to_model_types(ds, mf.model, &dropped);
    if (dropped > 0) std::cerr << "note: " << dropped << " edges of types the model does not have are ignored\n";
    const std::vector<pgm::CrfGraphPrediction> pred = predictor.predict(mf.model, graphs, args->dataset);

    const std::string& marginals_name = predictor.marginals_method();
    if (args->format == "json" || !args->json.empty()) {
      const nlohmann::ordered_json doc =
          to_json(args->model, args->dataset, predictor.method(), marginals_name, mf.model, graphs, pred);
      if (args->format == "json") json_output::write(args->out, doc);
      if (!args->json.empty()) json_output::write(args->json, doc);
    }
    if (args->format != "json") {
      pgm::OutputFile out(args->out);
      write_csv(out.stream(), mf.model, graphs, pred, !marginals_name.empty());
      out.commit();
    }
    std::size_t nodes = 0;
    for (const auto& g : graphs) nodes += g.graph.nodes.size();
    if (!args->quiet)
      std::cerr << "pgm predict: " << graphs.size() << " graphs, " << nodes << " nodes, method " << predictor.method()
                << ", marginals " << (marginals_name.empty() ? "none" : marginals_name)
                << (args->out == "-" ? std::string() : " -> " + args->out) << '\n';
  });
}

}  // namespace pgm_app
