// `s2c bench env`: speed of the vectorized touchdown environment
// (backend/sim VecEnv) against raw MuJoCo on the same compiled model.
//
// env/step: one VecEnv::step of N games (each: clamp actions, robot control
// law per substep, sim.substeps x mj_step, measurement, referee, both players'
// policy and filter observations, auto-reset), random actions drawn before
// timing, split over a ThreadPool of T threads.
// env/raw_mj_step (the reference): one mjData per game of the same mjModel
// (world->model()), each iteration restoring every game to a state the
// environment itself visited (recorded beforehand from an environment run
// with the same seed and actions: qpos, qvel, act, warm start, ctrl) and
// calling mj_step sim.substeps times, split over the same ThreadPool. So both
// loops integrate the same physics from the same states; the difference is
// what the environment adds around mj_step.
// Goals: environment at most 10 % over raw mj_step; 2 threads >= 1.8x one.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "app/bench.h"
#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/robots/registry.h"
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
  // Recorded physics state per (step, game): qpos, qvel, act, qacc_warmstart, ctrl, time.
  int state_size = 0;
  std::vector<double> states;                 // [kRecordedSteps][n][state_size]
  double mean_contacts = 0;                   // over the recorded states

  const float* action(int p, int set) const {
    return actions[p].data() + size_t(set) * size_t(n) * size_t(act_dim[p]);
  }
  double* state(int step, int game) {
    return states.data() + (size_t(step) * size_t(n) + size_t(game)) * size_t(state_size);
  }
};

void save_state(const mjModel* m, const mjData* d, double* s) {
  double* p = s;
  p = std::copy(d->qpos, d->qpos + m->nq, p);
  p = std::copy(d->qvel, d->qvel + m->nv, p);
  p = std::copy(d->act, d->act + m->na, p);
  p = std::copy(d->qacc_warmstart, d->qacc_warmstart + m->nv, p);
  p = std::copy(d->ctrl, d->ctrl + m->nu, p);
  *p = d->time;
}

void load_state(const mjModel* m, mjData* d, const double* s) {
  const double* p = s;
  std::copy(p, p + m->nq, d->qpos);
  p += m->nq;
  std::copy(p, p + m->nv, d->qvel);
  p += m->nv;
  std::copy(p, p + m->na, d->act);
  p += m->na;
  std::copy(p, p + m->nv, d->qacc_warmstart);
  p += m->nv;
  std::copy(p, p + m->nu, d->ctrl);
  p += m->nu;
  d->time = *p;
}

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
  // Record the states an environment run visits (same seed, same actions as
  // the timed env/step loop, one thread: results do not depend on threads).
  f->state_size = m->nq + 2 * m->nv + m->na + m->nu + 1;
  f->states.resize(size_t(kRecordedSteps) * size_t(f->n) * size_t(f->state_size));
  sim::VecEnv venv(f->world, f->n, kSeed, nullptr);
  int set = 0;
  for (int k = 0; k < kWarmupSteps; ++k, set = (set + 1) % kActionSets)
    venv.step({f->action(0, set), f->action(1, set)});
  double contacts = 0;
  for (int k = 0; k < kRecordedSteps; ++k, set = (set + 1) % kActionSets) {
    for (int i = 0; i < f->n; ++i) {
      save_state(m, venv.env(i).data(), f->state(k, i));
      contacts += venv.env(i).data()->ncon;
    }
    venv.step({f->action(0, set), f->action(1, set)});
  }
  f->mean_contacts = contacts / (double(kRecordedSteps) * f->n);
  return f;
}

// Runs body once untimed, then the timed loop; sets rate counters from
// wall-clock time (control steps = games x iterations).
template <class F>
void timed_loop(benchmark::State& st, const Fixture& f, F&& body) {
  body();
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) body();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double ctrl = double(f.n) * double(st.iterations());
  st.counters["ctrl_steps/s"] = ctrl / s;
  st.counters["mj_steps/s"] = ctrl * f.substeps / s;
}

void env_step(benchmark::State& st, const Fixture& f, int threads) {
  ThreadPool pool(threads);
  sim::VecEnv venv(f.world, f.n, kSeed, &pool);
  int set = 0;
  for (int k = 0; k < kWarmupSteps; ++k, set = (set + 1) % kActionSets)
    venv.step({f.action(0, set), f.action(1, set)});
  timed_loop(st, f, [&] {
    venv.step({f.action(0, set), f.action(1, set)});
    set = (set + 1) % kActionSets;
    benchmark::ClobberMemory();
  });
}

void raw_mj_step(benchmark::State& st, Fixture& f, int threads) {
  ThreadPool pool(threads);
  const mjModel* m = f.world->model();
  std::vector<mjData*> data(size_t(f.n));
  for (auto& d : data) d = mj_makeData(m);
  for (int i = 0; i < f.n; ++i) {
    load_state(m, data[size_t(i)], f.state(0, i));
    mj_forward(m, data[size_t(i)]);
  }
  int k = 0;
  const std::function<void(int, int, int)> body = [&](int b, int e, int) {
    for (int i = b; i < e; ++i) {
      mjData* d = data[size_t(i)];
      load_state(m, d, f.state(k, i));
      for (int s = 0; s < f.substeps; ++s) mj_step(m, d);
    }
  };
  timed_loop(st, f, [&] {
    pool.parallel_for(f.n, body);
    k = (k + 1) % kRecordedSteps;
    benchmark::ClobberMemory();
  });
  for (auto& d : data) mj_deleteData(d);
}

std::string suffix(const EnvBenchOptions& o) { return "_" + o.robot + "_n" + std::to_string(o.envs); }

void summarize(const BenchResults& res, const EnvBenchOptions& o, const Fixture& f) {
  const int hw = ThreadPool::hardware_threads();
  std::printf("\nenv summary: %s vs %s, %d games, %d substeps of %.4f s, model nq %d nv %d nu %d, "
              "mean contacts %.1f, hardware threads %d\n",
              o.robot.c_str(), o.robot.c_str(), f.n, f.substeps, f.world->sim().physics_dt, f.world->model()->nq,
              f.world->model()->nv, f.world->model()->nu, f.mean_contacts, hw);
  double load[1] = {0};
  if (getloadavg(load, 1) == 1 && load[0] > 0.75 * hw)
    std::printf("  machine busy (load average %.1f on %d hardware threads): rates are depressed and the\n"
                "  thread speed-up is unreliable; the overhead ratio (same run) says more.\n",
                load[0], hw);
  std::vector<int> threads = {1};
  if (o.threads != 1) threads.push_back(o.threads);
  std::printf("  %-8s %16s %16s %16s %10s\n", "threads", "env ctrl steps/s", "env mj_steps/s", "raw mj_steps/s",
              "overhead");
  std::map<int, double> env_s, raw_s;
  for (int t : threads) {
    const std::string th = "/threads:" + std::to_string(t);
    const BenchResult* e = find_result(res, "env/step" + suffix(o) + th);
    const BenchResult* r = find_result(res, "env/raw_mj_step" + suffix(o) + th);
    if (!e || !r) continue;
    env_s[t] = e->seconds;
    raw_s[t] = r->seconds;
    const double ctrl = f.n / e->seconds;
    const double overhead = 100.0 * (e->seconds / r->seconds - 1.0);
    std::printf("  %-8d %16.0f %16.0f %16.0f %9.1f%%  goal <= 10%%: %s\n", t, ctrl, ctrl * f.substeps,
                f.n * f.substeps / r->seconds, overhead, overhead <= 10.0 ? "met" : "MISS");
  }
  if (env_s.count(1) && env_s.count(o.threads) && o.threads != 1) {
    const double se = env_s[1] / env_s[o.threads], sr = raw_s[1] / raw_s[o.threads];
    std::printf("  %d-thread speed-up: env %.2fx, raw mj_step %.2fx", o.threads, se, sr);
    if (o.threads == 2) std::printf("  goal env >= 1.8x: %s", se >= 1.8 ? "met" : "MISS");
    if (o.threads > hw) std::printf("  (more threads than the %d hardware threads)", hw);
    std::printf("\n");
  }
  std::printf("  (median wall time per VecEnv::step of all games; \"overhead\" = env time / raw time - 1 for\n"
              "   the same number of mj_step calls from the same recorded states, measured in this run.\n"
              "   A shared machine inflates both; compare ratios, and repeat with --repetitions.)\n");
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
      "before timing. Benchmarks (one iteration = one control step of all N games):\n"
      "  env/step_R_nN/threads:T        VecEnv::step over a ThreadPool of T threads\n"
      "  env/raw_mj_step_R_nN/threads:T reference: sim.substeps x mj_step per game on one mjData per\n"
      "                                 game of the same mjModel, from states the environment visited\n"
      "Goals: environment overhead <= 10 % over raw mj_step; 2 threads >= 1.8x one thread.";
  s.add_options = [opts](CLI::App& cmd) {
    cmd.add_option("--robot", opts->robot, "robot model of both players")
        ->capture_default_str()
        ->check(CLI::IsMember(std::vector<std::string>{"go2", "planar"}));
    cmd.add_option("--envs", opts->envs, "number of games N")->capture_default_str()->check(CLI::Range(1, 100000));
    cmd.add_option("--threads", opts->threads, "threads T of the second row (the first is 1)")
        ->capture_default_str()
        ->check(CLI::Range(1, 256));
  };
  s.register_benchmarks = [opts, fixture] {
    *fixture = make_fixture(*opts);
    std::shared_ptr<Fixture> f = *fixture;
    // Each environment row right before its reference row, so the pair sees
    // the same machine load.
    std::vector<int> threads = {1};
    if (opts->threads != 1) threads.push_back(opts->threads);
    for (int t : threads) {
      const std::string th = "/threads:" + std::to_string(t);
      benchmark::RegisterBenchmark(("env/step" + suffix(*opts) + th).c_str(),
                                   [f, t](benchmark::State& st) { env_step(st, *f, t); })
          ->Unit(benchmark::kMillisecond)->UseRealTime();
      benchmark::RegisterBenchmark(("env/raw_mj_step" + suffix(*opts) + th).c_str(),
                                   [f, t](benchmark::State& st) { raw_mj_step(st, *f, t); })
          ->Unit(benchmark::kMillisecond)->UseRealTime();
    }
  };
  s.summarize = [opts, fixture](const BenchResults& r) {
    if (*fixture) summarize(r, *opts, **fixture);
  };
  return s;
}

}  // namespace s2c::app
