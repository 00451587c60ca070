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
#include "backend/filter/learned.h"
#include "backend/nn/checkpoint.h"
#include "backend/policy/task_policy.h"
#include "backend/sim/observation.h"
#include "backend/sim/robots/registry.h"
#include "backend/sim/trajectory.h"
#include "training/arena/arena.h"
#include "backend/sim/world.h"

namespace s2c::app {
namespace {

struct SimOptions {
  ConfigOptions cfg;
  std::string game, robot, opponent, policy = "scripted", strategy0, strategy1, record, dump_xml;
  std::string policy0, policy1, filter_dir;
  std::array<bool, 2> filtered{false, false};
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
  if ((o.filtered[0] || o.filtered[1]) && o.filter_dir.empty())
    throw_input("--filtered0/--filtered1", "--filter", "", "a filtered seat needs the filter folder");

  auto world = sim::World::build(c.sim, c.game);
  if (!o.dump_xml.empty()) write_file_atomic(o.dump_xml, world->xml());
  ThreadPool pool(o.threads);

  // Each seat: a trained policy (optionally behind the filter) or a script.
  std::array<arena::Player, 2> seat;
  std::array<std::string, 2> names;
  for (int p = 0; p < 2; ++p) {
    const std::string& file = p == 0 ? o.policy0 : o.policy1;
    if (!file.empty()) {
      auto ck = nn::Checkpoint::load(file);
      auto pol = std::make_shared<policy::TaskPolicy>(policy::TaskPolicy::load(ck, "seat" + std::to_string(p)));
      policy::PolicyMeta want;
      want.robot = world->robot(p).trained_as();
      want.variant = c.game.variant;
      want.player = p;
      want.obs_dim = sim::policy_obs_dim(world->robot(p));
      want.act_dim = world->robot(p).action_dim();
      pol->check_compatible(want, file);
      seat[p].policy = pol;
      names[p] = pol->meta().method + " policy";
    } else {
      std::string s = p == 0 ? o.strategy0 : o.strategy1;
      if (s.empty()) s = o.policy == "random" ? "random" : sim::default_strategy(c.game, p);
      seat[p].scripted = s;
      names[p] = s;
    }
    if (o.filtered[p]) {
      filter::FilterMeta want;
      want.robot = world->robot(p).trained_as();
      seat[p].filter = filter::load_filter(o.filter_dir, c.filter, want);
      names[p] += " + " + c.filter.kind;
    }
  }
  // A recording holds exactly the episodes counted: play them one after another.
  const int n = o.record.empty() ? std::min(o.envs, o.episodes) : 1;
  std::printf("s2c sim: %s game, %s (%s) vs %s (%s), %d episodes, seed %lld, %d games on %d threads\n",
              c.game.variant.c_str(), c.sim.player0.c_str(), names[0].c_str(),
              c.sim.player1.c_str(), names[1].c_str(), o.episodes, (long long)o.seed, n,
              pool.size());

  arena::MatchOptions mo;
  mo.games = o.episodes;
  mo.seed = uint64_t(o.seed);
  mo.parallel = n;
  std::unique_ptr<sim::TrajectoryCsv> rec;
  if (!o.record.empty()) {
    rec = std::make_unique<sim::TrajectoryCsv>(o.record, *world, seat[0].filter != nullptr);
    mo.observer = [&](int g, const sim::Env& env, const float* x0, const float* x1, const filter::Decision* d) {
      sim::FilterColumns fc;
      if (d) fc = {int(d->mode), d->q_hat, d->value, d->threshold, d->correction};
      rec->step(g, env, x0, x1, d ? &fc : nullptr);
    };
    mo.on_end = [&](int g, const sim::EpisodeSummary& sum) { rec->end(g, sum); };
  }
  std::vector<sim::EpisodeSummary> done;
  for (auto& r : arena::play(world, seat[0], seat[1], mo, &pool)) done.push_back(r.summary);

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
  cmd->add_option("--robot", o.robot, "player 0's robot (sim.player0)")
      ->check(CLI::IsMember(sim::policy_robot_names()));
  cmd->add_option("--opponent", o.opponent,
                  "player 1's robot (sim.player1)")
      ->check(CLI::IsMember(sim::robot_names()));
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
  cmd->add_option("--policy0", o.policy0, "player 0 plays this trained policy (a checkpoint with seat0, e.g. selected.ckpt)");
  cmd->add_option("--policy1", o.policy1, "player 1 plays this trained policy (seat1 of the checkpoint)");
  cmd->add_option("--filter", o.filter_dir, "stage-1 filter folder for the --filtered seats");
  cmd->add_flag("--filtered0", o.filtered[0], "player 0 acts through the filter (config section filter)");
  cmd->add_flag("--filtered1", o.filtered[1], "player 1 acts through the filter");
  cmd->add_option("--record", o.record,
                  "write the trajectory of every episode to this CSV (plays one game at a time)");
  cmd->add_option("--dump-xml", o.dump_xml, "write the assembled MJCF world to this file");
  cmd->callback([] { run_sim(o); });
}

}  // namespace s2c::app
