// `s2c report`: rebuilds the experiment report (training/eval) from games
// files written by the tournament: Markdown, CSV and LaTeX tables, gnuplot
// figures. Useful on its own and as the last step of `s2c experiment`.
#include <cstdio>
#include <map>

#include "app/commands.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/progress.h"
#include "training/eval/report.h"

namespace s2c::app {

namespace {

struct ReportOptionsCli {
  std::vector<std::string> games;
  std::vector<std::string> curves;
  std::string game = "symmetric";
  std::string out;
  std::string title = "S2C experiment report";
  std::string setup;
  int bootstrap = 1000;
  uint64_t seed = 0;
  int threads = 0;
  std::string anchor = "min";
  bool no_figures = false;
  std::string gnuplot = "gnuplot";
};

// "GAME=PATH" or "PATH" (then the game is --game).
std::pair<std::string, std::string> split_game(const std::string& arg, const std::string& flag,
                                               const std::string& default_game) {
  const size_t eq = arg.find('=');
  if (eq != std::string::npos && arg.substr(0, eq).find('/') == std::string::npos) {
    const std::string g = arg.substr(0, eq);
    if (!eval::valid_game_name(g)) throw_input(flag, "game", g, "expected symmetric=PATH or asymmetric=PATH");
    return {g, arg.substr(eq + 1)};
  }
  return {default_game, arg};
}

void run_report(const ReportOptionsCli& c) {
  if (!eval::valid_game_name(c.game)) throw_input("--game", "game", c.game, "expected symmetric|asymmetric");
  if (c.anchor != "min" && c.anchor != "mean") throw_input("--elo-anchor", "anchor", c.anchor, "expected min|mean");
  if (c.bootstrap < 0) throw_input("--bootstrap", "replicates", std::to_string(c.bootstrap), "expected >= 0");
  std::map<std::string, std::vector<std::string>> files, curve_dirs;
  for (const auto& a : c.games) {
    auto [g, p] = split_game(a, "--games", c.game);
    files[g].push_back(p);
  }
  for (const auto& a : c.curves) {
    auto [g, p] = split_game(a, "--curves", c.game);
    curve_dirs[g].push_back(p);
  }
  for (const auto& [g, dirs] : curve_dirs)
    if (!files.count(g)) throw_input("--curves", "game", g, "no --games were given for this game");

  eval::ReportInput in;
  in.title = c.title;
  if (!c.setup.empty()) in.setup = read_file(c.setup);
  for (const auto& [g, paths] : files) {
    eval::GameResults r;
    r.game = g;
    r.games = eval::read_and_merge_games(paths);
    if (r.games.empty()) throw_input(paths.front(), "games", "0", "expected at least one game record");
    for (size_t i = 0; i < paths.size(); ++i) r.source += (i ? ", " : "") + paths[i];
    for (const auto& d : curve_dirs[g]) {
      auto cs = eval::find_training_curves(d);
      r.curves.insert(r.curves.end(), cs.begin(), cs.end());
    }
    in.results.push_back(std::move(r));
  }
  eval::ReportOptions o;
  o.bootstrap.replicates = c.bootstrap;
  o.bootstrap.seed = c.seed;
  o.bootstrap.threads = c.threads;
  o.elo.anchor = c.anchor == "min" ? eval::EloAnchor::min : eval::EloAnchor::mean;
  o.figures = !c.no_figures;
  o.gnuplot = c.gnuplot;
  auto out = eval::write_report(in, o, c.out);
  for (const auto& e : out.evaluations) {
    std::string line = "s2c report: " + e.game + ": " + std::to_string(e.agg.games) + " games, " +
                       std::to_string(e.table.size()) + " players";
    int best = -1;
    for (size_t m = 0; m < e.elo.method_rating.size(); ++m)
      if (best < 0 || e.elo.method_rating[m] > e.elo.method_rating[best]) best = int(m);
    if (best >= 0)
      line += "; first by Elo: " + eval::method_display(e.table.methods[best]) + " (" +
              Progress::num(e.elo.method_rating[best], 4) + ")";
    std::printf("%s\n", line.c_str());
  }
  std::printf("s2c report: wrote %s/report.md and %zu other files\n", c.out.c_str(), out.files.size() - 1);
}

}  // namespace

void add_report_command(CLI::App& app) {
  static ReportOptionsCli o;
  auto* cmd = app.add_subcommand(
      "report", "Rebuild the experiment report (tables, Elo, exploitability, figures) from games files");
  cmd->add_option("--games", o.games,
                  "games.csv of a tournament, as PATH or GAME=PATH (GAME: symmetric|asymmetric); repeat to merge "
                  "partial files or to add the other game")
      ->required();
  cmd->add_option("--game", o.game, "the game of a plain --games PATH or --curves DIR: symmetric|asymmetric");
  cmd->add_option("--curves", o.curves,
                  "folder of training logs, DIR/<method>/seed<K>.csv or DIR/<method>/seed<K>/train.csv, as DIR or "
                  "GAME=DIR");
  cmd->add_option("--out", o.out, "report folder (created; files are replaced atomically)")->required();
  cmd->add_option("--title", o.title, "report title");
  cmd->add_option("--setup", o.setup, "Markdown file pasted into the report's Setup section");
  cmd->add_option("--bootstrap", o.bootstrap, "bootstrap replicates for the Elo intervals (0: none)");
  cmd->add_option("--seed", o.seed, "bootstrap seed");
  cmd->add_option("--threads", o.threads, "bootstrap threads (0: one per core; results do not depend on it)");
  cmd->add_option("--elo-anchor", o.anchor, "shift Elo so the lowest method (min) or the mean method (mean) is 0");
  cmd->add_flag("--no-figures", o.no_figures, "skip the PNG figures (no gnuplot needed)");
  cmd->add_option("--gnuplot", o.gnuplot, "gnuplot program to run");
  cmd->callback([] { run_report(o); });
}

}  // namespace s2c::app
