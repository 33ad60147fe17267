#pragma once
// What both programs do around CLI11: the --version flag, and the exit
// status and message of an error (docs/pgm/cli.md, "Exit status"):
//
// - 0: success (also --help and --version);
// - 2: a usage error, known from the command line alone: a CLI11 parse error
//   (unknown flag, missing argument, a value its check refuses), a UsageError
//   thrown by a command for a bad flag value, or a pgm::OptionsError (an
//   unknown method or parameter, a method that cannot do the task asked);
// - 1: a runtime error (a file that cannot be read or written, a model too
//   wide, a failed solve), any other exception.
//
// Either error is one line on stderr, "PROGRAM: MESSAGE".

#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "pgm/inference.hpp"

namespace cli_main {

/// A flag value a command refuses (exit status 2).
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A CLI11 check that a flag's value is one `parse` accepts (a library parse
/// function that throws for an unknown name): a refused value is then a
/// usage error naming the flag, before any work is done.
template <class Parse>
CLI::Validator accepted_by(Parse parse, const std::string& description) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          (void)parse(text);
        } catch (const std::exception& e) {
          return e.what();
        }
        return {};
      },
      description);
}

/// `message` on one line: line breaks become "; ".
inline std::string one_line(std::string message) {
  while (!message.empty() && (message.back() == '\n' || message.back() == '\r')) message.pop_back();
  std::string out;
  for (char c : message) {
    if (c == '\n') {
      out += "; ";
    } else if (c != '\r') {
      out += c;
    }
  }
  return out;
}

/// Adds --version, printing "PROGRAM VERSION".
inline void add_version_flag(CLI::App& app, const std::string& program, const std::string& version) {
  app.set_version_flag("--version", program + " " + version, "Print the program's version and exit");
}

/// Parses and runs the command line; returns the exit status described above.
inline int run(CLI::App& app, int argc, char** argv, const std::string& program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << program << ": " << one_line(e.what()) << " (see " << program << " --help)\n";
    return 2;
  } catch (const UsageError& e) {
    std::cerr << program << ": " << one_line(e.what()) << '\n';
    return 2;
  } catch (const pgm::OptionsError& e) {
    std::cerr << program << ": " << one_line(e.what()) << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << one_line(e.what()) << '\n';
    return 1;
  }
  return 0;
}

}  // namespace cli_main
