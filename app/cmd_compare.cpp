// `s2c compare A B`: do two runs of one experiment reach the same conclusions
// within seed-level noise (training/eval/compare.h)? A and B are experiment
// folders (their tournament/GAME/games.csv, and exploit/GAME/NAME/seedK when
// they ran trained best responses) or games.csv files. Exit code 1
// when they contradict each other, 0 when they agree within noise.
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "training/eval/compare.h"
#include "training/exploit/exploit.h"

namespace s2c::app {

namespace {

struct CompareCli {
  std::string a, b;
  std::string label_a = "A", label_b = "B";
  std::string game = "symmetric";
  std::string out;
  int bootstrap = 500;
  uint64_t seed = 0;
  int threads = 0;
};

// GAME -> games.csv of a run folder, or {game: file} for a plain file.
std::vector<std::pair<std::string, std::string>> games_files(const std::string& path, const std::string& game) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, std::string>> out;
  if (fs::is_regular_file(path)) return {{game, path}};
  if (!fs::is_directory(path)) throw_input(path, "run", path, "expected an experiment folder or a games.csv file");
  for (const char* g : {"asymmetric", "symmetric"}) {
    const std::string f = path + "/tournament/" + g + "/games.csv";
    if (fs::is_regular_file(f)) out.push_back({g, f});
  }
  if (out.empty()) throw_input(path, "tournament", "none", "expected DIR/tournament/GAME/games.csv (a finished experiment)");
  return out;
}

void run_compare(const CompareCli& c) {
  if (!eval::valid_game_name(c.game)) throw_input("--game", "game", c.game, "expected symmetric|asymmetric");
  if (c.bootstrap < 100)
    throw_input("--bootstrap", "replicates", std::to_string(c.bootstrap), "expected >= 100 (the intervals are the test)");
  const auto fa = games_files(c.a, c.game), fb = games_files(c.b, c.game);
  eval::ReportOptions o;
  o.bootstrap.replicates = c.bootstrap;
  o.bootstrap.seed = c.seed;
  o.bootstrap.threads = c.threads;
  o.elo.anchor = eval::EloAnchor::mean;
  o.figures = false;
  std::vector<eval::GameCompare> games;
  for (const auto& [g, file_a] : fa) {
    std::string file_b;
    for (const auto& [h, f] : fb)
      if (h == g) file_b = f;
    if (file_b.empty()) continue;
    auto load = [&](const std::string& f, const std::string& run) {
      namespace fs = std::filesystem;
      eval::GameResults r;
      r.game = g;
      r.source = f;
      r.games = eval::read_games(f);
      // A run folder's trained best responses, when it has them (the
      // claim on them is compared too).
      if (fs::is_directory(run)) r.responses = exploit::read_responses(run, g);
      return eval::evaluate(r, o);
    };
    const auto ea = load(file_a, c.a), eb = load(file_b, c.b);
    games.push_back(eval::compare_runs(ea, eb, file_b));
  }
  if (games.empty()) throw_input(c.b, "tournament", fb.front().first, "no game in common with " + c.a);
  const std::string md = "# " + c.label_a + " vs " + c.label_b + "\n\n" + c.label_a + ": `" + c.a + "`; " +
                         c.label_b + ": `" + c.b + "`\n\n" + eval::compare_markdown(games, c.label_a, c.label_b);
  int contradictions = 0;
  for (const auto& g : games) contradictions += g.contradictions;
  if (c.out.empty()) {
    std::fputs(md.c_str(), stdout);
  } else {
    write_file_atomic(c.out, md);
    for (const auto& g : games)
      std::printf("s2c compare: %s: %s (%zu order flips, %d contradictions, %d of %zu methods differ)\n",
                  g.game.c_str(), g.contradictions ? "the runs contradict each other" : "agree within noise",
                  g.flips.size(), g.contradictions, g.differing, g.methods.size());
    std::printf("s2c compare: wrote %s\n", c.out.c_str());
  }
  if (contradictions > 0) set_exit_code(1);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  static CompareCli o;
  auto* cmd = app.add_subcommand(
      "compare", "Do two runs of one experiment (two builds, two machines) agree within seed-level noise?");
  cmd->add_option("A", o.a, "the first run: an experiment folder or a games.csv file")->required();
  cmd->add_option("B", o.b, "the second run, of the same config")->required();
  cmd->add_option("--label-a", o.label_a, "name of the first run in the tables (e.g. native)");
  cmd->add_option("--label-b", o.label_b, "name of the second run (e.g. portable)");
  cmd->add_option("--game", o.game, "the game of plain games.csv files: symmetric|asymmetric");
  cmd->add_option("--out", o.out, "write the Markdown here (atomically) instead of to stdout");
  cmd->add_option("--bootstrap", o.bootstrap, "cluster-bootstrap replicates per run (>= 100)");
  cmd->add_option("--seed", o.seed, "bootstrap seed");
  cmd->add_option("--threads", o.threads, "bootstrap threads (0: one per core; results do not depend on it)");
  cmd->footer(
      "Exit code 0: the runs agree within noise; 1: they contradict each other (a claim holds in one and fails in "
      "the other, or both are sure of opposite Elo orders); 2: bad input.");
  cmd->callback([] { run_compare(o); });
}

}  // namespace s2c::app
