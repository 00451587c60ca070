// `s2c bench walker`: speed of the walker's training environment
// (training/walker WalkerEnv: one go2 under the walker, the world
// `s2c walker train` uses) against raw MuJoCo on the same models.
//
// One benchmark per thread count T, one iteration = one control step of N
// walker environments, measured twice, alternately, on the same ThreadPool:
//   env  WalkerEnv::step of every environment (clip the residual, the
//        walker's gait targets, feed-forward and PD at each substep,
//        sim.substeps x mj_step, measurement, reward, fall check, walker
//        observation, auto-reset), residuals drawn before timing as the
//        untrained policy samples them (normal, std exp(init_log_std));
//   raw  (the reference, app/bench_raw.h) one mjData per environment of that
//        environment's own randomized model, restored to a state the
//        environment visited and stepped sim.substeps times with the ctrl
//        its substeps received.
// Pushes are off (the reference replays ctrl, not the push forces), the rest
// of the training setup (randomization, command schedule) is the config's.
// Goals: environment at most 10 % over raw mj_step; 2 threads >= 1.8x one.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/bench.h"
#include "app/bench_raw.h"
#include "app/commands.h"
#include "app/config.h"
#include "backend/base/rng.h"
#include "backend/base/thread_pool.h"
#include "training/walker/trainer.h"
#include "training/walker/walker_env.h"

namespace s2c::app {

namespace {

struct WalkerBenchOptions {
  ConfigOptions cfg;
  int envs = 32;
  int threads = 2;
};

constexpr uint64_t kSeed = 13;
constexpr int kWarmupSteps = 100;    // control steps run untimed before anything is timed or recorded
constexpr int kActionSets = 256;     // pregenerated residual batches, cycled
constexpr int kRecordedSteps = 256;  // recorded states per environment for the raw reference

struct Fixture {
  walker::WalkerTrainConfig cfg;
  std::shared_ptr<const sim::World> world;
  int n = 0, substeps = 0;
  std::vector<float> actions;  // [kActionSets][n][kWalkerActDim]
  std::unique_ptr<RawRecording> rec;
  double mean_contacts = 0;
  long falls = 0;  // episodes ended by a fall while recording

  const float* action(int set, int env) const {
    return actions.data() + (size_t(set) * size_t(n) + size_t(env)) * sim::kWalkerActDim;
  }
  std::vector<std::unique_ptr<walker::WalkerEnv>> make_envs() const {
    std::vector<std::unique_ptr<walker::WalkerEnv>> envs;
    for (int i = 0; i < n; ++i)
      envs.push_back(std::make_unique<walker::WalkerEnv>(world, cfg.walker, derive_seed(kSeed, 6, uint64_t(i))));
    return envs;
  }
};

std::shared_ptr<Fixture> make_fixture(const WalkerBenchOptions& o) {
  auto f = std::make_shared<Fixture>();
  load_config(o.cfg, f->cfg, {});
  walker::validate(f->cfg, o.cfg.file.empty() ? "config" : o.cfg.file);
  f->cfg.walker.pushes.enabled = false;
  f->world = walker::walker_world(f->cfg);
  f->n = o.envs;
  f->substeps = f->world->sim().substeps;
  Rng rng(derive_seed(kSeed, 0xAC7));
  const double std = std::exp(f->cfg.ppo.init_log_std);
  f->actions.resize(size_t(kActionSets) * size_t(f->n) * sim::kWalkerActDim);
  for (float& a : f->actions) a = float(std::clamp(rng.normal(0.0, std), -1.0, 1.0));
  // Record what the environments visit (one thread; results do not depend on threads).
  auto envs = f->make_envs();
  const mjModel* m0 = envs[0]->model();
  f->rec = std::make_unique<RawRecording>(kRecordedSteps, f->n, m0, f->substeps);
  int set = 0;
  for (int k = 0; k < kWarmupSteps; ++k, set = (set + 1) % kActionSets)
    for (int i = 0; i < f->n; ++i) envs[size_t(i)]->step(f->action(set, i));
  std::vector<double> ctrl;
  std::vector<mjData*> replay(size_t(f->n));
  for (int i = 0; i < f->n; ++i) replay[size_t(i)] = mj_makeData(envs[size_t(i)]->model());
  double contacts = 0;
  for (int k = 0; k < kRecordedSteps; ++k, set = (set + 1) % kActionSets) {
    for (int i = 0; i < f->n; ++i) {
      auto& e = *envs[size_t(i)];
      f->rec->save(k, i, e.model(), e.data());
      contacts += e.data()->ncon;
      ctrl.clear();
      e.record_ctrl(&ctrl);
      const walker::StepInfo info = e.step(f->action(set, i));
      e.record_ctrl(nullptr);
      std::copy(ctrl.begin(), ctrl.end(), f->rec->ctrl(k, i));
      if (info.fell || info.truncated) {  // reset: nothing to compare
        f->falls += info.fell;
        continue;
      }
      // The reference's own replay of this period, on this environment's model.
      raw_period(e.model(), replay[size_t(i)], *f->rec, k, i);
      ++f->rec->replay_checked;
      f->rec->replay_exact += std::equal(e.data()->qpos, e.data()->qpos + e.model()->nq, replay[size_t(i)]->qpos);
    }
  }
  for (auto* d : replay) mj_deleteData(d);
  f->mean_contacts = contacts / (double(kRecordedSteps) * f->n);
  return f;
}

void walker_vs_raw(benchmark::State& st, const Fixture& f, int threads) {
  ThreadPool pool(threads);
  auto envs = f.make_envs();
  RawGames raw(*f.rec, [&envs](int i) { return envs[size_t(i)]->model(); });
  int set = 0;
  auto env_step = [&] {
    pool.parallel_for(f.n, [&](int b, int e, int) {
      for (int i = b; i < e; ++i) envs[size_t(i)]->step(f.action(set, i));
    });
    set = (set + 1) % kActionSets;
  };
  for (int k = 0; k < kWarmupSteps; ++k) env_step();
  raw.step(pool);
  time_against_raw(st, env_step, [&] { raw.step(pool); }, f.n, double(f.n) * f.substeps);
}

std::string suffix(const WalkerBenchOptions& o) { return "_n" + std::to_string(o.envs); }

void summarize(const BenchResults& res, const WalkerBenchOptions& o, const Fixture& f) {
  const mjModel* m = f.world->model();
  std::printf("\nwalker summary: %d walker environments (one go2 each, pushes off), %d substeps of %.4f s, "
              "model nq %d nv %d nu %d, mean contacts %.1f, hardware threads %d\n",
              f.n, f.substeps, f.world->sim().physics_dt, m->nq, m->nv, m->nu, f.mean_contacts,
              ThreadPool::hardware_threads());
  std::printf("  reference replay: %ld of %ld recorded control periods reproduce the environment's qpos bit for bit"
              " (%ld falls while recording)\n",
              f.rec->replay_exact, f.rec->replay_checked, f.falls);
  print_against_raw(res, "walker/step" + suffix(o), o.threads, f.substeps);
  std::printf("  (env = WalkerEnv::step of every environment over the pool; raw = the same number of mj_step\n"
              "   calls on each environment's own model from the same recorded states, alternated with it step\n"
              "   by step; overhead = env / raw - 1. Repeat with --repetitions for the spread.)\n");
}

}  // namespace

BenchSuite bench_walker() {
  auto opts = std::make_shared<WalkerBenchOptions>();
  auto fixture = std::make_shared<std::shared_ptr<Fixture>>();
  BenchSuite s;
  s.name = "walker";
  s.help = "the walker's training environment (one go2 under the walker): steps/s against raw mj_step";
  s.details =
      "N walker environments (s2c walker train's world and task, pushes off), residuals drawn before\n"
      "timing like the untrained policy's samples. Benchmarks, one iteration = one control step of all N:\n"
      "  walker/step_nN/threads:T  WalkerEnv::step over a ThreadPool of T threads (the reported time),\n"
      "                            alternated with the reference: sim.substeps x mj_step per environment\n"
      "                            on its own model, from states the environment visited (counters\n"
      "                            raw_mj_steps/s, overhead_%, cpu_overhead_%)\n"
      "Goals: environment overhead <= 10 % over raw mj_step; 2 threads >= 1.8x one thread.";
  s.add_options = [opts](CLI::App& cmd) {
    add_config_options(&cmd, opts->cfg, "sim and walker settings (default: built-in; assets/walker/walker.yaml)");
    cmd.add_option("--envs", opts->envs, "number of walker environments N")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    cmd.add_option("--threads", opts->threads, "threads T of the second row (the first is 1)")
        ->capture_default_str()
        ->check(CLI::Range(1, 256));
  };
  s.register_benchmarks = [opts, fixture] {
    *fixture = make_fixture(*opts);
    std::shared_ptr<Fixture> f = *fixture;
    register_thread_rows("walker/step" + suffix(*opts), opts->threads,
                         [f](benchmark::State& st, int t) { walker_vs_raw(st, *f, t); });
  };
  s.summarize = [opts, fixture](const BenchResults& r) {
    if (*fixture) summarize(r, *opts, **fixture);
  };
  return s;
}

}  // namespace s2c::app
