// `s2c sim`: play touchdown games with random or scripted players and print
// the outcome counts by cause; optionally record a trajectory CSV.
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/thread_pool.h"
#include "backend/sim/controllers.h"
#include "backend/sim/trajectory.h"
#include "backend/sim/vec_env.h"
#include "backend/sim/world.h"

namespace s2c::app {
namespace {

struct SimOptions {
  ConfigOptions cfg;
  std::string game, robot, opponent, policy = "scripted", strategy0, strategy1, record, dump_xml;
  int episodes = 20, envs = 8, threads = 0;
  int64_t seed = 1;
};

std::string player_label(const game::Rules& r, int p) {
  if (r.kind() == game::Variant::Asymmetric) return p == 0 ? "attacker" : "defender";
  return "player " + std::to_string(p);
}

void run_sim(const SimOptions& o) {
  Config c;
  std::vector<std::string> flags;
  if (!o.game.empty()) flags.push_back("game.variant=" + o.game);
  if (!o.robot.empty()) flags.push_back("sim.player0=" + o.robot);
  if (!o.opponent.empty()) flags.push_back("sim.player1=" + o.opponent);
  load_config(o.cfg, c, flags);
  if (o.episodes < 1) throw_input("--episodes", "episodes", std::to_string(o.episodes), "expected >= 1");
  if (o.envs < 1) throw_input("--envs", "envs", std::to_string(o.envs), "expected >= 1");

  auto world = sim::World::build(c.sim, c.game);
  if (!o.dump_xml.empty()) write_file_atomic(o.dump_xml, world->xml());
  ThreadPool pool(o.threads);
  // A recording holds exactly the episodes counted: play them one after another.
  const int n = o.record.empty() ? std::min(o.envs, o.episodes) : 1;
  sim::VecEnv ve(world, n, uint64_t(o.seed), &pool);

  std::array<std::string, 2> names;
  std::array<std::unique_ptr<sim::Controller>, 2> ctl;
  for (int p = 0; p < 2; ++p) {
    std::string s = p == 0 ? o.strategy0 : o.strategy1;
    if (s.empty()) s = o.policy == "random" ? "random" : sim::default_strategy(c.game, p);
    names[p] = s;
    ctl[p] = sim::make_controller(s, n, derive_seed(uint64_t(o.seed), 0xC7, p));
  }
  std::printf("s2c sim: %s game, %s (%s) vs %s (%s), %d episodes, seed %lld, %d games on %d threads\n",
              c.game.variant.c_str(), c.sim.player0.c_str(), names[0].c_str(),
              c.sim.player1.c_str(), names[1].c_str(), o.episodes, (long long)o.seed, n,
              pool.size());

  std::unique_ptr<sim::TrajectoryCsv> rec;
  std::array<int, 2> A = {ve.action_dim(0), ve.action_dim(1)};
  if (!o.record.empty()) rec = std::make_unique<sim::TrajectoryCsv>(o.record, *world, false);

  std::array<std::vector<float>, 2> act = {std::vector<float>(size_t(n) * A[0]),
                                           std::vector<float>(size_t(n) * A[1])};
  std::vector<sim::EpisodeSummary> done;
  int rec_episode = 0;
  while (int(done.size()) < o.episodes) {
    for (int p = 0; p < 2; ++p) ctl[p]->act(ve, p, act[p].data());
    ve.step({act[0].data(), act[1].data()});
    for (int p = 0; p < 2; ++p) ctl[p]->after_step(ve);
    if (rec && rec_episode < o.episodes) {
      // After an auto-reset game 0 already shows the next episode: a finished
      // episode gets its end row from the summary instead.
      if (ve.done()[0]) rec->end(rec_episode++, ve.finished()[0].second);
      else rec->step(rec_episode, ve.env(0), ve.executed(0), ve.executed(1));
    }
    for (auto& [i, s] : ve.finished())
      if (int(done.size()) < o.episodes) done.push_back(s);
  }

  // Outcome counts by cause.
  std::map<std::string, int> count;
  double steps = 0;
  std::array<int, 2> wins{}, safe{};
  int draws = 0;
  for (auto& s : done) {
    const auto& v = s.verdict;
    std::string key;
    switch (v.cause) {
      case game::Cause::Touchdown: key = "touchdown by " + player_label(c.game, v.winner); break;
      case game::Cause::Contact: key = "contact, " + player_label(c.game, v.fault) + " at fault"; break;
      case game::Cause::Fell: key = "fell: " + player_label(c.game, v.fault); break;
      case game::Cause::OutOfBounds: key = "out of bounds: " + player_label(c.game, v.fault); break;
      case game::Cause::TimeOut: key = "time out"; break;
      case game::Cause::Draw: key = "draw (both lines at once)"; break;
      default: key = "?";
    }
    count[key]++;
    steps += s.steps;
    if (v.winner >= 0) wins[v.winner]++;
    else draws++;
    for (int p = 0; p < 2; ++p) safe[p] += !s.violated[p];
  }
  const double N = double(done.size());
  std::printf("\n  %-34s %7s %7s\n", "outcome", "count", "share");
  for (auto& [k, v] : count) std::printf("  %-34s %7d %6.1f%%\n", k.c_str(), v, 100.0 * v / N);
  std::printf("\n  wins: %s %d, %s %d, draws %d\n", player_label(c.game, 0).c_str(), wins[0],
              player_label(c.game, 1).c_str(), wins[1], draws);
  std::printf("  safe rate: %s %.1f%%, %s %.1f%%\n", player_label(c.game, 0).c_str(),
              100.0 * safe[0] / N, player_label(c.game, 1).c_str(), 100.0 * safe[1] / N);
  std::printf("  mean episode length: %.2f s (%.1f steps)\n", steps / N * c.game.control_dt, steps / N);
  if (rec) std::printf("  trajectory: %s\n", o.record.c_str());
}

}  // namespace

void add_sim_command(CLI::App& app) {
  static SimOptions o;
  auto* cmd = app.add_subcommand(
      "sim", "Play touchdown games with random or scripted players; print outcomes by cause");
  add_config_options(cmd, o.cfg, "game and sim settings");
  cmd->add_option("--game", o.game, "symmetric | asymmetric (overrides game.variant)")
      ->check(CLI::IsMember({"symmetric", "asymmetric"}));
  cmd->add_option("--robot", o.robot, "player 0's robot: go2 | planar (sim.player0)")
      ->check(CLI::IsMember({"go2", "planar"}));
  cmd->add_option("--opponent", o.opponent, "player 1: go2 | planar | human (sim.player1)")
      ->check(CLI::IsMember({"go2", "planar", "human"}));
  cmd->add_option("--policy", o.policy, "random | scripted (both players)")->capture_default_str()
      ->check(CLI::IsMember({"random", "scripted"}));
  cmd->add_option("--strategy0", o.strategy0, "player 0's controller: random or a strategy name");
  cmd->add_option("--strategy1", o.strategy1,
                  "player 1's controller: random, still, goal, intercept, rush, feint, zigzag, "
                  "hug, ram, herd, wander");
  cmd->add_option("--episodes", o.episodes, "episodes to play")->capture_default_str();
  cmd->add_option("--seed", o.seed, "random seed")->capture_default_str();
  cmd->add_option("--envs", o.envs, "games simulated in parallel")->capture_default_str();
  cmd->add_option("--threads", o.threads, "worker threads (0: one per core)")->capture_default_str();
  cmd->add_option("--record", o.record,
                  "write the trajectory of every episode to this CSV (plays one game at a time)");
  cmd->add_option("--dump-xml", o.dump_xml, "write the assembled MJCF world to this file");
  cmd->callback([] { run_sim(o); });
}

}  // namespace s2c::app
