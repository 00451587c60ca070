// s2c: one executable, one subcommand per job. This file only wires the
// subcommands (each in app/cmd_*.cpp) and maps failures to exit codes:
// 0 success, 1 runtime failure, 2 bad input (flags, files, keys, values).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "app/commands.h"
#include "backend/base/error.h"

namespace s2c::app {
extern const char* const kRevision;  // git describe at build time (app/revision.cmake)
}

// CLI11 acts on --help before it looks at the command words, so
// `s2c NOSUCH --help` would print the top-level help and exit 0. The command
// words (those before the first option) are therefore checked first: a word
// where a command has subcommands and no positional arguments must name one.
// Returns the one-line error, or "" when the words are fine.
static std::string check_command_words(CLI::App& app, int argc, char** argv) {
  CLI::App* cur = &app;
  std::string path = "s2c";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') break;
    auto subs = cur->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) break;
    CLI::App* next = nullptr;
    for (CLI::App* s : subs)
      if (s->check_name(word)) next = s;
    if (!next) {
      if (!cur->get_options([](CLI::Option* o) { return o->get_positional(); }).empty()) break;
      std::string names;
      for (CLI::App* s : subs) names += (names.empty() ? "" : ", ") + s->get_name();
      return "unknown command '" + word + "' of '" + path + "' (one of: " + names + ")";
    }
    cur = next;
    path += " " + word;
  }
  return "";
}

int main(int argc, char** argv) {
  CLI::App app{"s2c — Safety to Competence: safe, competitive robot policies.\n"
               "Train a robust safety filter and task policies for the touchdown game,\n"
               "evaluate them in tournaments, and run hardware trials from the console.",
               "s2c"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("s2c ") + S2C_VERSION + " (revision " + s2c::app::kRevision + ")");
  app.failure_message(CLI::FailureMessage::help);
  s2c::app::add_all_commands(app);
  if (std::string bad = check_command_words(app, argc, argv); !bad.empty()) {
    std::fprintf(stderr, "s2c: error: %s (see --help)\n", bad.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "s2c: error: %s (see --help)\n", e.what());
    return 2;
  } catch (const s2c::InputError& e) {
    std::fprintf(stderr, "s2c: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "s2c: failed: %s\n", e.what());
    return 1;
  }
  return s2c::app::exit_code();
}
