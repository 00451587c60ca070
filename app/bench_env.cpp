// `s2c bench env`: speed of the vectorized touchdown environment
// (backend/sim VecEnv) against raw MuJoCo on the same compiled model.
//
// One benchmark per thread count T, one iteration = one control step of N
// games, measured twice, alternately, on the same ThreadPool of T threads:
//   env  VecEnv::step (per game: clamp actions, robot control law per
//        substep, sim.substeps x mj_step, measurement, referee, both
//        players' policy and filter observations, auto-reset), random
//        actions drawn before timing;
//   raw  (the reference) one mjData per game of the same mjModel
//        (world->model()), each restored to a state the environment itself
//        visited (recorded beforehand from an environment run with the same
//        seed and actions: qpos, qvel, act, warm start, ctrl; ~1 KB copied per
//        game) and stepped sim.substeps times with mj_step.
// Both integrate the same physics from the same states; the difference is
// what the environment adds around mj_step. Alternating step by step lets
// both see the same load on a shared machine; the calling thread's CPU time
// gives an overhead that other processes do not inflate.
// Goals: environment at most 10 % over raw mj_step; 2 threads >= 1.8x one.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/bench.h"
#include "app/bench_raw.h"
#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/vec_env.h"
#include "backend/sim/world.h"

namespace s2c::app {

namespace {

struct EnvBenchOptions {
  std::string robot = "go2";
  int envs = 64;
  int threads = 2;
};

constexpr uint64_t kSeed = 11;
constexpr int kWarmupSteps = 50;   // control steps run untimed before anything is timed or recorded
constexpr int kActionSets = 256;   // pregenerated random action batches, cycled
constexpr int kRecordedSteps = 256;  // recorded states per game for the raw reference

// The world, the random actions and the recorded states, built once per run.
struct Fixture {
  std::shared_ptr<const sim::World> world;
  int n = 0, substeps = 0;
  std::array<int, 2> act_dim{};
  std::array<std::vector<float>, 2> actions;  // [kActionSets][n][act_dim]
  std::unique_ptr<RawRecording> rec;          // kRecordedSteps periods per game
  double mean_contacts = 0;                   // over the recorded states

  const float* action(int p, int set) const {
    return actions[p].data() + size_t(set) * size_t(n) * size_t(act_dim[p]);
  }
};

std::shared_ptr<Fixture> make_fixture(const EnvBenchOptions& o) {
  auto f = std::make_shared<Fixture>();
  sim::SimConfig sc;
  sc.player0 = sc.player1 = o.robot;
  f->world = sim::World::build(sc, game::Rules{});
  f->n = o.envs;
  f->substeps = sc.substeps;
  const mjModel* m = f->world->model();
  Rng rng(derive_seed(kSeed, 0xAC7));
  for (int p = 0; p < 2; ++p) {
    f->act_dim[p] = f->world->robot(p).action_dim();
    f->actions[p].resize(size_t(kActionSets) * size_t(f->n) * size_t(f->act_dim[p]));
    for (float& a : f->actions[p]) a = float(rng.uniform(-1.0, 1.0));
  }
  // Record what an environment run visits (same seed and actions as the
  // timed loop, one thread: results do not depend on threads). The ctrl of
  // each substep comes from a scratch copy of the game (Env::snapshot /
  // restore) driven through the robots' own control laws, as Env::step does.
  f->rec = std::make_unique<RawRecording>(kRecordedSteps, f->n, m, f->substeps);
  sim::VecEnv venv(f->world, f->n, kSeed, nullptr);
  sim::Env scratch(f->world, 0);
  mjData* replay = mj_makeData(m);
  std::vector<double> a;
  std::vector<std::vector<double>> qpos_after(size_t(f->n));
  int set = 0;
  for (int k = 0; k < kWarmupSteps; ++k, set = (set + 1) % kActionSets)
    venv.step({f->action(0, set), f->action(1, set)});
  double contacts = 0;
  for (int k = 0; k < kRecordedSteps; ++k, set = (set + 1) % kActionSets) {
    for (int i = 0; i < f->n; ++i) {
      f->rec->save(k, i, m, venv.env(i).data());
      contacts += venv.env(i).data()->ncon;
      scratch.restore(venv.env(i).snapshot());
      for (int p = 0; p < 2; ++p) {
        const float* ap = f->action(p, set) + size_t(i) * size_t(f->act_dim[p]);
        a.assign(ap, ap + f->act_dim[p]);  // in [-1, 1] already: Env::step's clamp leaves them
        scratch.robot(p).set_action(a.data());
      }
      double* ctrl = f->rec->ctrl(k, i);
      for (int s = 0; s < f->substeps; ++s, ctrl += m->nu) {
        for (int p = 0; p < 2; ++p) scratch.robot(p).before_substep(m, scratch.data(), s);
        std::copy(scratch.data()->ctrl, scratch.data()->ctrl + m->nu, ctrl);
        mj_step(m, scratch.data());
      }
      // The reference's own replay of this period, checked after the step.
      raw_period(m, replay, *f->rec, k, i);
      qpos_after[size_t(i)].assign(replay->qpos, replay->qpos + m->nq);
    }
    venv.step({f->action(0, set), f->action(1, set)});
    for (int i = 0; i < f->n; ++i) {
      if (venv.done()[i]) continue;  // reset: nothing to compare
      ++f->rec->replay_checked;
      f->rec->replay_exact += std::equal(qpos_after[size_t(i)].begin(), qpos_after[size_t(i)].end(),
                                    venv.env(i).data()->qpos);
    }
  }
  mj_deleteData(replay);
  f->mean_contacts = contacts / (double(kRecordedSteps) * f->n);
  return f;
}

// One iteration = one control step of all games in the environment, then
// the same number of mj_step calls in the raw reference, on the same pool.
void env_vs_raw(benchmark::State& st, Fixture& f, int threads) {
  ThreadPool pool(threads);
  sim::VecEnv venv(f.world, f.n, kSeed, &pool);
  RawGames raw(*f.rec, [m = f.world->model()](int) { return m; });
  int set = 0;
  for (int k = 0; k < kWarmupSteps; ++k, set = (set + 1) % kActionSets)
    venv.step({f.action(0, set), f.action(1, set)});
  raw.step(pool);
  time_against_raw(
      st,
      [&] {
        venv.step({f.action(0, set), f.action(1, set)});
        set = (set + 1) % kActionSets;
      },
      [&] { raw.step(pool); }, f.n, double(f.n) * f.substeps);
}

std::string suffix(const EnvBenchOptions& o) { return "_" + o.robot + "_n" + std::to_string(o.envs); }

void summarize(const BenchResults& res, const EnvBenchOptions& o, const Fixture& f) {
  const int hw = ThreadPool::hardware_threads();
  std::printf("\nenv summary: %s vs %s, %d games, %d substeps of %.4f s, model nq %d nv %d nu %d, "
              "mean contacts %.1f, hardware threads %d\n",
              o.robot.c_str(), o.robot.c_str(), f.n, f.substeps, f.world->sim().physics_dt, f.world->model()->nq,
              f.world->model()->nv, f.world->model()->nu, f.mean_contacts, hw);
  std::printf("  reference replay: %ld of %ld recorded control periods reproduce the environment's qpos bit for bit\n",
              f.rec->replay_exact, f.rec->replay_checked);
  print_against_raw(res, "env/step" + suffix(o), o.threads, f.substeps);
  std::printf("  (env = VecEnv::step of all games; raw = the same number of mj_step calls from the same recorded\n"
              "   states, alternated with it step by step on the same thread pool; overhead = env / raw - 1,\n"
              "   from wall time and from the calling thread's CPU time (the goal is judged on the latter:\n"
              "   it is immune to other processes). Repeat with --repetitions for the spread.)\n");
}

}  // namespace

BenchSuite bench_env() {
  auto opts = std::make_shared<EnvBenchOptions>();
  auto fixture = std::make_shared<std::shared_ptr<Fixture>>();
  BenchSuite s;
  s.name = "env";
  s.help = "vectorized environment: steps/s against raw mj_step on the same model, 1 and T threads";
  s.details =
      "N games of ROBOT vs ROBOT (default rules and sim settings, no filter), random actions drawn\n"
      "before timing. Benchmarks, one iteration = one control step of all N games:\n"
      "  env/step_R_nN/threads:T   VecEnv::step over a ThreadPool of T threads (the reported time),\n"
      "                            alternated with the reference: sim.substeps x mj_step per game on\n"
      "                            one mjData per game of the same mjModel, from states the environment\n"
      "                            visited (counters raw_mj_steps/s, overhead_%, cpu_overhead_%)\n"
      "Goals: environment overhead <= 10 % over raw mj_step; 2 threads >= 1.8x one thread.";
  s.add_options = [opts](CLI::App& cmd) {
    cmd.add_option("--robot", opts->robot, "robot model of both players")
        ->capture_default_str()
        ->check(CLI::IsMember(sim::policy_robot_names()));
    cmd.add_option("--envs", opts->envs, "number of games N")->capture_default_str()->check(CLI::Range(1, 100000));
    cmd.add_option("--threads", opts->threads, "threads T of the second row (the first is 1)")
        ->capture_default_str()
        ->check(CLI::Range(1, 256));
  };
  s.register_benchmarks = [opts, fixture] {
    *fixture = make_fixture(*opts);
    std::shared_ptr<Fixture> f = *fixture;
    register_thread_rows("env/step" + suffix(*opts), opts->threads,
                         [f](benchmark::State& st, int t) { env_vs_raw(st, *f, t); });
  };
  s.summarize = [opts, fixture](const BenchResults& r) {
    if (*fixture) summarize(r, *opts, **fixture);
  };
  return s;
}

}  // namespace s2c::app
