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
#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/bench.h"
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
  // Recorded per (step, game): the physics state at the start of the control
  // step (qpos, qvel, act, qacc_warmstart, time) and the ctrl the robots'
  // control laws wrote before each of its substeps (substeps x nu).
  int state_size = 0;
  std::vector<double> states;                 // [kRecordedSteps][n][state_size]
  double mean_contacts = 0;                   // over the recorded states
  long replay_checked = 0, replay_exact = 0;  // replays that reproduced the environment bit for bit

  const float* action(int p, int set) const {
    return actions[p].data() + size_t(set) * size_t(n) * size_t(act_dim[p]);
  }
  double* state(int step, int game) {
    return states.data() + (size_t(step) * size_t(n) + size_t(game)) * size_t(state_size);
  }
};

int base_state_size(const mjModel* m) { return m->nq + 2 * m->nv + m->na + 1; }

void save_state(const mjModel* m, const mjData* d, double* s) {
  double* p = s;
  p = std::copy(d->qpos, d->qpos + m->nq, p);
  p = std::copy(d->qvel, d->qvel + m->nv, p);
  p = std::copy(d->act, d->act + m->na, p);
  p = std::copy(d->qacc_warmstart, d->qacc_warmstart + m->nv, p);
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
  d->time = *p;
}

// One control period of the raw reference for one game: the recorded state,
// then for each substep the recorded ctrl and mj_step.
void raw_period(const mjModel* m, mjData* d, const double* s, int substeps) {
  load_state(m, d, s);
  const double* ctrl = s + base_state_size(m);
  for (int k = 0; k < substeps; ++k, ctrl += m->nu) {
    std::copy(ctrl, ctrl + m->nu, d->ctrl);
    mj_step(m, d);
  }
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
  // Record what an environment run visits (same seed and actions as the
  // timed loop, one thread: results do not depend on threads). The ctrl of
  // each substep comes from a scratch copy of the game (Env::snapshot /
  // restore) driven through the robots' own control laws, as Env::step does.
  f->state_size = base_state_size(m) + f->substeps * m->nu;
  f->states.resize(size_t(kRecordedSteps) * size_t(f->n) * size_t(f->state_size));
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
      double* st = f->state(k, i);
      save_state(m, venv.env(i).data(), st);
      contacts += venv.env(i).data()->ncon;
      scratch.restore(venv.env(i).snapshot());
      for (int p = 0; p < 2; ++p) {
        const float* ap = f->action(p, set) + size_t(i) * size_t(f->act_dim[p]);
        a.assign(ap, ap + f->act_dim[p]);  // in [-1, 1] already: Env::step's clamp leaves them
        scratch.robot(p).set_action(a.data());
      }
      double* ctrl = st + base_state_size(m);
      for (int s = 0; s < f->substeps; ++s, ctrl += m->nu) {
        for (int p = 0; p < 2; ++p) scratch.robot(p).before_substep(m, scratch.data(), s);
        std::copy(scratch.data()->ctrl, scratch.data()->ctrl + m->nu, ctrl);
        mj_step(m, scratch.data());
      }
      // The reference's own replay of this period, checked after the step.
      raw_period(m, replay, st, f->substeps);
      qpos_after[size_t(i)].assign(replay->qpos, replay->qpos + m->nq);
    }
    venv.step({f->action(0, set), f->action(1, set)});
    for (int i = 0; i < f->n; ++i) {
      if (venv.done()[i]) continue;  // reset: nothing to compare
      ++f->replay_checked;
      f->replay_exact += std::equal(qpos_after[size_t(i)].begin(), qpos_after[size_t(i)].end(),
                                    venv.env(i).data()->qpos);
    }
  }
  mj_deleteData(replay);
  f->mean_contacts = contacts / (double(kRecordedSteps) * f->n);
  return f;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The raw reference: one mjData per game of the world's model, restored to
// a recorded environment state before each control period.
class RawGames {
 public:
  explicit RawGames(Fixture& f) : f_(f), m_(f.world->model()), data_(size_t(f.n)) {
    for (auto& d : data_) d = mj_makeData(m_);
    for (int i = 0; i < f.n; ++i) {
      load_state(m_, data_[size_t(i)], f.state(0, i));
      mj_forward(m_, data_[size_t(i)]);
    }
    body_ = [this](int b, int e, int) {
      for (int i = b; i < e; ++i) raw_period(m_, data_[size_t(i)], f_.state(k_, i), f_.substeps);
    };
  }
  ~RawGames() {
    for (auto& d : data_) mj_deleteData(d);
  }
  RawGames(const RawGames&) = delete;
  RawGames& operator=(const RawGames&) = delete;
  // One control period of every game.
  void step(ThreadPool& pool) {
    pool.parallel_for(f_.n, body_);
    k_ = (k_ + 1) % kRecordedSteps;
  }

 private:
  Fixture& f_;
  const mjModel* m_;
  std::vector<mjData*> data_;
  int k_ = 0;
  std::function<void(int, int, int)> body_;
};

// One iteration = one control step of all games in the environment, then
// the same number of mj_step calls in the raw reference, on the same pool:
// alternating at this grain, both see the same machine load. The reported
// time (manual) is the environment's; the reference is in the counters.
void env_vs_raw(benchmark::State& st, Fixture& f, int threads) {
  ThreadPool pool(threads);
  sim::VecEnv venv(f.world, f.n, kSeed, &pool);
  RawGames raw(f);
  int set = 0;
  for (int k = 0; k < kWarmupSteps; ++k, set = (set + 1) % kActionSets)
    venv.step({f.action(0, set), f.action(1, set)});
  raw.step(pool);
  double env_wall = 0, raw_wall = 0, env_cpu = 0, raw_cpu = 0;
  for (auto _ : st) {
    const double w0 = wall_seconds(), c0 = thread_cpu_seconds();
    venv.step({f.action(0, set), f.action(1, set)});
    benchmark::ClobberMemory();
    const double w1 = wall_seconds(), c1 = thread_cpu_seconds();
    raw.step(pool);
    benchmark::ClobberMemory();
    const double w2 = wall_seconds(), c2 = thread_cpu_seconds();
    set = (set + 1) % kActionSets;
    st.SetIterationTime(w1 - w0);
    env_wall += w1 - w0;
    raw_wall += w2 - w1;
    env_cpu += c1 - c0;
    raw_cpu += c2 - c1;
  }
  const double it = double(st.iterations());
  st.counters["env_ctrl_steps/s"] = f.n * it / env_wall;
  st.counters["raw_mj_steps/s"] = f.n * f.substeps * it / raw_wall;
  st.counters["overhead_%"] = 100.0 * (env_wall / raw_wall - 1.0);
  // CPU time of the calling thread (it runs chunk 0 of every parallel_for):
  // not inflated by time the scheduler gives to other processes.
  st.counters["env_cpu_ms"] = 1e3 * env_cpu / it;
  st.counters["raw_cpu_ms"] = 1e3 * raw_cpu / it;
  st.counters["cpu_overhead_%"] = 100.0 * (env_cpu / raw_cpu - 1.0);
}

std::string suffix(const EnvBenchOptions& o) { return "_" + o.robot + "_n" + std::to_string(o.envs); }

double counter(const BenchResult& r, const char* name) {
  auto it = r.counters.find(name);
  return it == r.counters.end() ? 0.0 : it->second;
}

void summarize(const BenchResults& res, const EnvBenchOptions& o, const Fixture& f) {
  const int hw = ThreadPool::hardware_threads();
  std::printf("\nenv summary: %s vs %s, %d games, %d substeps of %.4f s, model nq %d nv %d nu %d, "
              "mean contacts %.1f, hardware threads %d\n",
              o.robot.c_str(), o.robot.c_str(), f.n, f.substeps, f.world->sim().physics_dt, f.world->model()->nq,
              f.world->model()->nv, f.world->model()->nu, f.mean_contacts, hw);
  std::printf("  reference replay: %ld of %ld recorded control periods reproduce the environment's qpos bit for bit\n",
              f.replay_exact, f.replay_checked);
  double load[1] = {0};
  const bool busy = getloadavg(load, 1) == 1 && load[0] > 0.75 * hw;
  if (busy)
    std::printf("  machine busy (load average %.1f on %d hardware threads): wall rates are depressed and the\n"
                "  thread speed-up is unreliable; the CPU-time overhead says more.\n",
                load[0], hw);
  std::vector<int> threads = {1};
  if (o.threads != 1) threads.push_back(o.threads);
  std::printf("  %-7s %15s %15s %15s %13s %13s\n", "threads", "env ctrl st/s", "env mj_step/s", "raw mj_step/s",
              "overhead wall", "overhead cpu");
  std::map<int, const BenchResult*> row;
  for (int t : threads) {
    const BenchResult* r = find_result(res, "env/step" + suffix(o) + "/threads:" + std::to_string(t));
    if (!r) continue;
    row[t] = r;
    const double ctrl = counter(*r, "env_ctrl_steps/s"), ow = counter(*r, "overhead_%"),
                 oc = counter(*r, "cpu_overhead_%");
    std::printf("  %-7d %15.0f %15.0f %15.0f %12.1f%% %12.1f%%  goal <= 10%%: %s\n", t, ctrl, ctrl * f.substeps,
                counter(*r, "raw_mj_steps/s"), ow, oc, oc <= 10.0 ? "met" : "MISS");
  }
  if (row.count(1) && row.count(o.threads) && o.threads != 1) {
    const BenchResult &a = *row[1], &b = *row[o.threads];
    const double se = counter(b, "env_ctrl_steps/s") / counter(a, "env_ctrl_steps/s");
    const double sr = counter(b, "raw_mj_steps/s") / counter(a, "raw_mj_steps/s");
    const double split = counter(a, "env_cpu_ms") / counter(b, "env_cpu_ms");
    std::printf("  %d-thread speed-up (wall): env %.2fx, raw mj_step %.2fx", o.threads, se, sr);
    if (o.threads == 2) std::printf("  goal env >= 1.8x: %s", se >= 1.8 ? "met" : "MISS");
    if (o.threads > hw) std::printf("  (more threads than the %d hardware threads)", hw);
    std::printf("\n  work split: the calling thread's CPU per step is 1/%.2f of the 1-thread step's\n", split);
  }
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
        ->check(CLI::IsMember(std::vector<std::string>{"go2", "go2walk", "planar"}));
    cmd.add_option("--envs", opts->envs, "number of games N")->capture_default_str()->check(CLI::Range(1, 100000));
    cmd.add_option("--threads", opts->threads, "threads T of the second row (the first is 1)")
        ->capture_default_str()
        ->check(CLI::Range(1, 256));
  };
  s.register_benchmarks = [opts, fixture] {
    *fixture = make_fixture(*opts);
    std::shared_ptr<Fixture> f = *fixture;
    std::vector<int> threads = {1};
    if (opts->threads != 1) threads.push_back(opts->threads);
    for (int t : threads)
      benchmark::RegisterBenchmark(("env/step" + suffix(*opts) + "/threads:" + std::to_string(t)).c_str(),
                                   [f, t](benchmark::State& st) { env_vs_raw(st, *f, t); })
          ->Unit(benchmark::kMillisecond)
          ->UseManualTime();
  };
  s.summarize = [opts, fixture](const BenchResults& r) {
    if (*fixture) summarize(r, *opts, **fixture);
  };
  return s;
}

}  // namespace s2c::app
