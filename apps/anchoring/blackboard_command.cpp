// anchoring blackboard FILE objects [--at T] | history SYMBOL | changes --from T1 --to T2
//                          | export [--yaml] [--out F] | import LISTING.yaml | check
// Queries and edits a blackboard store (docs/anchoring/blackboard.md).
#include <charconv>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "anchoring/blackboard.hpp"
#include "anchoring/fluent_listing.hpp"
#include "pgm/output_file.hpp"
#include "cli_main.hpp"
#include "commands.hpp"
#include "flag_checks.hpp"
#include "json_output.hpp"

namespace anchoring_app {

namespace {

struct BlackboardArgs {
  std::string store;
  double at = 0.0;
  std::string symbol;
  double from = 0.0;
  double to = 0.0;
  bool yaml = false;
  std::string out;
  std::string listing;
  std::string json;
  bool quiet = false;
};

anchoring::Blackboard open_read_only(const std::string& path) {
  anchoring::Blackboard::Options o;
  o.store.mode = anchoring::BlackboardStore::Mode::kReadOnly;
  return anchoring::Blackboard(path, o);
}

// A time in its shortest exact form (stamps like 25357.284 keep all digits).
std::string time_text(double t) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), t);
  return std::string(buf, r.ptr);
}

std::string fixed(double v, int digits = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void print_state_header(std::ostream& out) {
  out << "symbol\tclass\tx\ty\tz\troll\tpitch\tyaw\tbox_x\tbox_y\tbox_z\tbox_size_x\tbox_size_y\tbox_size_z\n";
}

void print_state(std::ostream& out, const anchoring::ObjectState& s) {
  out << s.symbol << '\t' << s.category << '\t' << fixed(s.pose.position.x()) << '\t' << fixed(s.pose.position.y())
      << '\t' << fixed(s.pose.position.z()) << '\t' << fixed(s.pose.roll) << '\t' << fixed(s.pose.pitch) << '\t'
      << fixed(s.pose.yaw) << '\t' << fixed(s.box_pose.position.x()) << '\t' << fixed(s.box_pose.position.y()) << '\t'
      << fixed(s.box_pose.position.z()) << '\t' << fixed(s.box_size.x()) << '\t' << fixed(s.box_size.y()) << '\t'
      << fixed(s.box_size.z()) << '\n';
}

void print_fluents(std::ostream& out, const char* what, const std::vector<anchoring::Fluent>& fs) {
  for (const auto& f : fs) {
    out << what << '\t' << f.class_name << '\t' << f.instance << '\t' << time_text(f.start_time) << '\t'
        << (f.finish_time ? time_text(*f.finish_time) : std::string("open")) << '\n';
  }
}

nlohmann::ordered_json pose_json(const anchoring::Pose& p) {
  return {{"x", p.position.x()}, {"y", p.position.y()}, {"z", p.position.z()},
          {"roll", p.roll},      {"pitch", p.pitch},    {"yaw", p.yaw}};
}

nlohmann::ordered_json state_json(const anchoring::ObjectState& s) {
  return {{"symbol", s.symbol},
          {"class", s.category},
          {"pose", pose_json(s.pose)},
          {"box_pose", pose_json(s.box_pose)},
          {"box_size", {s.box_size.x(), s.box_size.y(), s.box_size.z()}}};
}

nlohmann::ordered_json fluents_json(const std::vector<anchoring::Fluent>& fs) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& f : fs) {
    a.push_back({{"class", f.class_name},
                 {"instance", f.instance},
                 {"start", f.start_time},
                 {"finish", f.finish_time ? nlohmann::ordered_json(*f.finish_time) : nlohmann::ordered_json(nullptr)}});
  }
  return a;
}

// --json FILE|- on a query: '-' replaces the table on stdout.
void add_json_flag(CLI::App& cmd, std::string& json, const std::string& format) {
  cmd.add_option("--json", json,
                 "Also write the result as JSON (format " + format +
                     ") to this file ('-': stdout, instead of the "
                     "table)");
}

void check_json_output(const BlackboardArgs& args) {
  if (!args.json.empty() && args.json != "-") pgm::ensure_not_an_input(args.json, {args.store});
}

}  // namespace

void add_blackboard_command(CLI::App& app) {
  auto args = std::make_shared<BlackboardArgs>();
  CLI::App* bb = app.add_subcommand("blackboard", "Query, export and import a blackboard store of object fluents");
  bb->add_option("FILE", args->store, "Blackboard store (SQLite file)")->required();
  bb->require_subcommand(1);

  CLI::App* objects = bb->add_subcommand("objects", "Objects valid at a time (default: now)");
  CLI::Option* at = objects->add_option("--at", args->at, "Time in seconds")->check(flag_checks::finite());
  add_json_flag(*objects, args->json, "anchoring-blackboard-objects");
  objects->callback([args, at] {
    check_json_output(*args);
    const auto board = open_read_only(args->store);
    const auto states = at->count() ? board.objects_at(args->at) : board.current_objects();
    if (args->json != "-") {
      print_state_header(std::cout);
      for (const auto& s : states) print_state(std::cout, s);
    }
    if (!args->json.empty()) {
      nlohmann::ordered_json doc = json_output::document("anchoring-blackboard-objects", 1);
      doc["store"] = args->store;
      doc["at"] = at->count() ? nlohmann::ordered_json(args->at) : nlohmann::ordered_json(nullptr);
      nlohmann::ordered_json objects_json = nlohmann::ordered_json::array();
      for (const auto& s : states) objects_json.push_back(state_json(s));
      doc["objects"] = std::move(objects_json);
      json_output::write(args->json, doc);
    }
  });

  CLI::App* history = bb->add_subcommand("history", "An object's trajectory over time");
  history->add_option("SYMBOL", args->symbol, "Object symbol, e.g. mug1")->required();
  add_json_flag(*history, args->json, "anchoring-blackboard-history");
  history->callback([args] {
    check_json_output(*args);
    const auto board = open_read_only(args->store);
    const auto points = board.history(args->symbol);
    if (points.empty()) {
      throw std::runtime_error(args->store + ": no object '" + args->symbol + "' on the blackboard");
    }
    if (args->json != "-") {
      std::cout << "start\tfinish\t";
      print_state_header(std::cout);
      for (const auto& p : points) {
        std::cout << time_text(p.start) << '\t' << (p.finish ? time_text(*p.finish) : std::string("open")) << '\t';
        print_state(std::cout, p.state);
      }
    }
    if (!args->json.empty()) {
      nlohmann::ordered_json doc = json_output::document("anchoring-blackboard-history", 1);
      doc["store"] = args->store;
      doc["symbol"] = args->symbol;
      nlohmann::ordered_json points_json = nlohmann::ordered_json::array();
      for (const auto& p : points) {
        nlohmann::ordered_json j = state_json(p.state);
        points_json.push_back(
            {{"start", p.start},
             {"finish", p.finish ? nlohmann::ordered_json(*p.finish) : nlohmann::ordered_json(nullptr)},
             {"state", std::move(j)}});
      }
      doc["points"] = std::move(points_json);
      json_output::write(args->json, doc);
    }
  });

  CLI::App* changes = bb->add_subcommand("changes", "Fluents started, ended or extended in (T1, T2]");
  changes->add_option("--from", args->from, "T1, seconds")->required()->check(flag_checks::finite());
  changes->add_option("--to", args->to, "T2, seconds")->required()->check(flag_checks::finite());
  add_json_flag(*changes, args->json, "anchoring-blackboard-changes");
  changes->callback([args] {
    if (args->to < args->from) throw cli_main::UsageError("--to must not be before --from");
    check_json_output(*args);
    const auto board = open_read_only(args->store);
    const auto c = board.changes(args->from, args->to);
    if (args->json != "-") {
      std::cout << "change\tclass\tinstance\tstart\tfinish\n";
      print_fluents(std::cout, "started", c.started);
      print_fluents(std::cout, "ended", c.ended);
      print_fluents(std::cout, "extended", c.extended);
    }
    if (!args->json.empty()) {
      nlohmann::ordered_json doc = json_output::document("anchoring-blackboard-changes", 1);
      doc["store"] = args->store;
      doc["from"] = args->from;
      doc["to"] = args->to;
      doc["started"] = fluents_json(c.started);
      doc["ended"] = fluents_json(c.ended);
      doc["extended"] = fluents_json(c.extended);
      json_output::write(args->json, doc);
    }
  });

  CLI::App* exp = bb->add_subcommand("export", "Write all fluents as a YAML listing (Listings 1, 2)");
  exp->add_flag("--yaml", args->yaml, "YAML fluent listing (the default and only format; may be omitted)");
  exp->add_option("--out,--output,-o", args->out, "Output file (default: stdout); written via a temporary file");
  exp->callback([args] {
    if (!args->out.empty()) pgm::ensure_not_an_input(args->out, {args->store});
    const auto board = open_read_only(args->store);
    const auto fluents = board.all_fluents();
    if (args->out.empty()) {
      anchoring::write_listing(std::cout, fluents);
    } else {
      anchoring::save_listing(args->out, fluents);
    }
  });

  CLI::App* imp = bb->add_subcommand("import", "Add the fluents of a YAML listing as external knowledge");
  imp->add_option("LISTING", args->listing, "YAML fluent listing")->required();
  imp->add_flag("--quiet,-q", args->quiet, "No summary on stderr");
  imp->callback([args] {
    const auto fluents = anchoring::load_listing(args->listing);
    anchoring::Blackboard::Options o;
    o.writer = "import";
    anchoring::Blackboard board(args->store, o);
    try {
      board.add_fluents(fluents);
    } catch (const anchoring::StoreError&) {
      throw;
    } catch (const anchoring::BlackboardError& e) {
      throw anchoring::BlackboardError(args->listing + ": " + e.what());
    }
    if (!args->quiet) std::cerr << "imported " << fluents.size() << " fluents into " << args->store << '\n';
  });

  CLI::App* check = bb->add_subcommand("check", "Check the store's structure");
  check->callback([args] {
    const auto board = open_read_only(args->store);
    const auto problems = board.store().check();
    for (const auto& p : problems) std::cout << p << '\n';
    if (!problems.empty()) {
      throw std::runtime_error(args->store + ": " + std::to_string(problems.size()) + " problems");
    }
    std::cout << "ok: " << board.store().frames().size() << " transactions, " << board.store().fluent_count()
              << " fluents\n";
  });
}

void add_blackboard_flags(CLI::App& run, BlackboardFlags& flags) {
  run.add_option("--blackboard", flags.path, "Write object fluents to this blackboard store (SQLite)");
  run.add_option("--blackboard-position-threshold", flags.options.position_threshold,
                 "Pose change (m) that writes new pose fluents")
      ->capture_default_str();
  run.add_option("--blackboard-angle-threshold", flags.options.angle_threshold,
                 "Orientation change (rad) that writes new pose fluents")
      ->capture_default_str();
  run.add_option("--blackboard-timeout", flags.options.timeout, "Seconds after which any pose change is written")
      ->capture_default_str();
}

std::optional<anchoring::Blackboard> open_blackboard(const BlackboardFlags& flags) {
  if (flags.path.empty()) return std::nullopt;
  return std::optional<anchoring::Blackboard>(std::in_place, flags.path, flags.options);
}

}  // namespace anchoring_app
