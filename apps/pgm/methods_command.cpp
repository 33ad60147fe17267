// pgm methods [--json FILE|-] [--markdown]: every inference method of the
// registry (pgm/methods.hpp) with its capabilities and options. --markdown
// prints the method table of docs/pgm/inference.md.
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_main.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "pgm/methods.hpp"

namespace pgm_app {

namespace {

std::string yes_no(bool b) { return b ? "yes" : "no"; }

std::string models_text(const pgm::MethodCapabilities& c) {
  if (c.pairwise_only && c.binary_only) return "binary pairwise";
  if (c.pairwise_only) return "pairwise";
  if (c.binary_only) return "binary";
  return "any";
}

std::string log_z_text(const pgm::MethodCapabilities& c) {
  if (!c.log_z) return "no";
  if (c.log_z_bound) return "lower bound";
  if (c.exact == pgm::Exactness::kAlways) return "exact";
  return "estimate";
}

std::string exact_text(pgm::Exactness e) {
  switch (e) {
    case pgm::Exactness::kNever: return "no";
    case pgm::Exactness::kOnTrees: return "on trees";
    case pgm::Exactness::kOnSubmodular: return "binary submodular";
    case pgm::Exactness::kAlways: return "always";
  }
  return "?";
}

std::string values_text(const pgm::OptionInfo& o, const std::string& separator) {
  if (o.kind != pgm::OptionKind::kChoice) return pgm::to_string(o.kind);
  std::string s;
  for (const std::string& c : o.choices) s += (s.empty() ? "" : separator) + c;
  return s;
}

// The default as a JSON value of the option's kind.
nlohmann::ordered_json typed_default(const pgm::OptionInfo& o) {
  switch (o.kind) {
    case pgm::OptionKind::kInteger: return nlohmann::ordered_json::parse(o.default_value);
    case pgm::OptionKind::kReal: return std::stod(o.default_value);
    case pgm::OptionKind::kBoolean: return o.default_value == "1";
    case pgm::OptionKind::kChoice: return o.default_value;
  }
  return o.default_value;
}

nlohmann::ordered_json methods_json() {
  nlohmann::ordered_json doc = json_output::document("pgm-methods", 1);
  nlohmann::ordered_json methods = nlohmann::ordered_json::array();
  for (const pgm::MethodInfo& m : pgm::method_infos()) {
    const pgm::MethodCapabilities& c = m.capabilities;
    nlohmann::ordered_json j;
    j["name"] = m.name;
    j["summary"] = m.summary;
    j["capabilities"] = {{"map", c.map},
                         {"marginals", c.marginals},
                         {"log_z", c.log_z},
                         {"log_z_bound", c.log_z_bound},
                         {"lower_bound", c.lower_bound},
                         {"pairwise_only", c.pairwise_only},
                         {"binary_only", c.binary_only},
                         {"exact", pgm::to_string(c.exact)}};
    nlohmann::ordered_json options = nlohmann::ordered_json::array();
    for (const pgm::OptionInfo& o : m.options) {
      nlohmann::ordered_json oj;
      oj["name"] = o.name;
      oj["kind"] = pgm::to_string(o.kind);
      oj["default"] = typed_default(o);
      oj["help"] = o.help;
      oj["choices"] = o.choices;
      options.push_back(std::move(oj));
    }
    j["options"] = std::move(options);
    methods.push_back(std::move(j));
  }
  doc["methods"] = std::move(methods);
  return doc;
}

void print_markdown(std::ostream& out) {
  out << "| method | MAP | marginals | log Z | MAP lower bound | models | exact | options (default) |\n"
      << "|---|---|---|---|---|---|---|---|\n";
  for (const pgm::MethodInfo& m : pgm::method_infos()) {
    const pgm::MethodCapabilities& c = m.capabilities;
    std::string options;
    for (const pgm::OptionInfo& o : m.options) {
      options += (options.empty() ? "" : ", ") + std::string("`") + o.name + "=" + values_text(o, "\\|") + "` (" +
                 o.default_value + ")";
    }
    out << "| `" << m.name << "` | " << yes_no(c.map) << " | " << yes_no(c.marginals) << " | " << log_z_text(c) << " | "
        << yes_no(c.lower_bound) << " | " << models_text(c) << " | " << exact_text(c.exact) << " | "
        << (options.empty() ? "none" : options) << " |\n";
  }
}

void print_text(std::ostream& out) {
  for (const pgm::MethodInfo& m : pgm::method_infos()) {
    const pgm::MethodCapabilities& c = m.capabilities;
    out << m.name << ": " << m.summary << '\n';
    out << "  MAP " << yes_no(c.map) << ", marginals " << yes_no(c.marginals) << ", log Z " << log_z_text(c)
        << ", MAP lower bound " << yes_no(c.lower_bound) << ", models " << models_text(c) << ", exact "
        << exact_text(c.exact) << '\n';
    for (const pgm::OptionInfo& o : m.options) {
      out << "  " << o.name << '=' << values_text(o, "|") << " (default " << o.default_value << "): " << o.help << '\n';
    }
  }
}

}  // namespace

void add_methods_command(CLI::App& app) {
  struct Args {
    std::string json;
    bool markdown = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "methods", "List every inference method with its capabilities and options (the method registry)");
  CLI::Option* json =
      cmd->add_option("--json", args->json,
                      "Write the list as JSON (format pgm-methods) to this file ('-': stdout, instead of the text)");
  cmd->add_flag("--markdown", args->markdown, "Print the method table of docs/pgm/inference.md instead of the text")
      ->excludes(json);
  cmd->callback([args]() {
    if (args->markdown) {
      print_markdown(std::cout);
      return;
    }
    if (args->json != "-") print_text(std::cout);
    if (!args->json.empty()) json_output::write(args->json, methods_json());
  });
}

}  // namespace pgm_app
