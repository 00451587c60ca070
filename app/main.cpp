// s2c: one executable, one subcommand per job. This file only wires the
// subcommands (each in app/cmd_*.cpp) and maps failures to exit codes:
// 0 success, 1 runtime failure, 2 bad input (flags, files, keys, values).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "app/commands.h"
#include "backend/base/error.h"

int main(int argc, char** argv) {
  CLI::App app{"s2c — Safety to Competence: safe, competitive robot policies.\n"
               "Train a robust safety filter and task policies for the touchdown game,\n"
               "evaluate them in tournaments, and run hardware trials from the console.",
               "s2c"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("s2c ") + S2C_VERSION);
  app.failure_message(CLI::FailureMessage::help);
  s2c::app::add_all_commands(app);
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
