#include "app/bench_raw.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace s2c::app {

namespace {
int base_size(const mjModel* m) { return m->nq + 2 * m->nv + m->na + 1; }
}  // namespace

RawRecording::RawRecording(int steps, int games, const mjModel* m, int substeps)
    : steps_(steps), games_(games), substeps_(substeps), base_(base_size(m)), size_(base_ + substeps * m->nu),
      data_(size_t(steps) * size_t(games) * size_t(size_)) {}

double* RawRecording::state(int step, int game) {
  return data_.data() + (size_t(step) * size_t(games_) + size_t(game)) * size_t(size_);
}
const double* RawRecording::state(int step, int game) const {
  return data_.data() + (size_t(step) * size_t(games_) + size_t(game)) * size_t(size_);
}

void RawRecording::save(int step, int game, const mjModel* m, const mjData* d) {
  double* p = state(step, game);
  p = std::copy(d->qpos, d->qpos + m->nq, p);
  p = std::copy(d->qvel, d->qvel + m->nv, p);
  p = std::copy(d->act, d->act + m->na, p);
  p = std::copy(d->qacc_warmstart, d->qacc_warmstart + m->nv, p);
  *p = d->time;
}

void raw_period(const mjModel* m, mjData* d, const RawRecording& rec, int step, int game) {
  const double* p = rec.state(step, game);
  std::copy(p, p + m->nq, d->qpos);
  p += m->nq;
  std::copy(p, p + m->nv, d->qvel);
  p += m->nv;
  std::copy(p, p + m->na, d->act);
  p += m->na;
  std::copy(p, p + m->nv, d->qacc_warmstart);
  p += m->nv;
  d->time = *p++;
  for (int k = 0; k < rec.substeps(); ++k, p += m->nu) {
    std::copy(p, p + m->nu, d->ctrl);
    mj_step(m, d);
  }
}

RawGames::RawGames(const RawRecording& rec, std::function<const mjModel*(int)> model)
    : rec_(rec), model_(std::move(model)), data_(size_t(rec.games())) {
  for (int i = 0; i < rec.games(); ++i) {
    data_[size_t(i)] = mj_makeData(model_(i));
    raw_period(model_(i), data_[size_t(i)], rec_, 0, i);
  }
  body_ = [this](int b, int e, int) {
    for (int i = b; i < e; ++i) raw_period(model_(i), data_[size_t(i)], rec_, k_, i);
  };
}

RawGames::~RawGames() {
  for (auto* d : data_) mj_deleteData(d);
}

void RawGames::step(ThreadPool& pool) {
  pool.parallel_for(rec_.games(), body_);
  k_ = (k_ + 1) % rec_.steps();
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void time_against_raw(benchmark::State& st, const std::function<void()>& env_step,
                      const std::function<void()>& raw_step, double ctrl_steps, double mj_steps) {
  double env_wall = 0, raw_wall = 0, env_cpu = 0, raw_cpu = 0;
  for (auto _ : st) {
    const double w0 = wall_seconds(), c0 = thread_cpu_seconds();
    env_step();
    benchmark::ClobberMemory();
    const double w1 = wall_seconds(), c1 = thread_cpu_seconds();
    raw_step();
    benchmark::ClobberMemory();
    const double w2 = wall_seconds(), c2 = thread_cpu_seconds();
    st.SetIterationTime(w1 - w0);
    env_wall += w1 - w0;
    raw_wall += w2 - w1;
    env_cpu += c1 - c0;
    raw_cpu += c2 - c1;
  }
  const double it = double(st.iterations());
  st.counters["env_ctrl_steps/s"] = ctrl_steps * it / env_wall;
  st.counters["raw_mj_steps/s"] = mj_steps * it / raw_wall;
  st.counters["overhead_%"] = 100.0 * (env_wall / raw_wall - 1.0);
  st.counters["env_cpu_ms"] = 1e3 * env_cpu / it;
  st.counters["raw_cpu_ms"] = 1e3 * raw_cpu / it;
  st.counters["cpu_overhead_%"] = 100.0 * (env_cpu / raw_cpu - 1.0);
}

namespace {
double counter(const BenchResult& r, const char* name) {
  auto it = r.counters.find(name);
  return it == r.counters.end() ? 0.0 : it->second;
}
}  // namespace

void register_thread_rows(const std::string& name, int threads_t,
                          const std::function<void(benchmark::State&, int)>& fn) {
  std::vector<int> threads = {1};
  if (threads_t != 1) threads.push_back(threads_t);
  for (int t : threads)
    benchmark::RegisterBenchmark((name + "/threads:" + std::to_string(t)).c_str(),
                                 [fn, t](benchmark::State& st) { fn(st, t); })
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime();
}

void print_against_raw(const BenchResults& res, const std::string& name, int threads_t, int substeps) {
  const int hw = ThreadPool::hardware_threads();
  double load[1] = {0};
  const bool busy = getloadavg(load, 1) == 1 && load[0] > 0.75 * hw;
  if (busy)
    std::printf("  machine busy (load average %.1f on %d hardware threads): wall rates are depressed and the\n"
                "  thread speed-up is unreliable; the CPU-time overhead says more.\n",
                load[0], hw);
  std::vector<int> threads = {1};
  if (threads_t != 1) threads.push_back(threads_t);
  std::printf("  %-7s %15s %15s %15s %13s %13s\n", "threads", "env ctrl st/s", "env mj_step/s", "raw mj_step/s",
              "overhead wall", "overhead cpu");
  std::map<int, const BenchResult*> row;
  for (int t : threads) {
    const BenchResult* r = find_result(res, name + "/threads:" + std::to_string(t));
    if (!r) continue;
    row[t] = r;
    const double ctrl = counter(*r, "env_ctrl_steps/s"), ow = counter(*r, "overhead_%"),
                 oc = counter(*r, "cpu_overhead_%");
    std::printf("  %-7d %15.0f %15.0f %15.0f %12.1f%% %12.1f%%  goal <= 10%%: %s\n", t, ctrl, ctrl * substeps,
                counter(*r, "raw_mj_steps/s"), ow, oc, oc <= 10.0 ? "met" : "MISS");
  }
  if (row.count(1) && row.count(threads_t) && threads_t != 1) {
    const BenchResult &a = *row[1], &b = *row[threads_t];
    const double se = counter(b, "env_ctrl_steps/s") / counter(a, "env_ctrl_steps/s");
    const double sr = counter(b, "raw_mj_steps/s") / counter(a, "raw_mj_steps/s");
    const double split = counter(a, "env_cpu_ms") / counter(b, "env_cpu_ms");
    std::printf("  %d-thread speed-up (wall): env %.2fx, raw mj_step %.2fx", threads_t, se, sr);
    if (threads_t == 2) std::printf("  goal env >= 1.8x: %s", se >= 1.8 ? "met" : "MISS");
    if (threads_t > hw) std::printf("  (more threads than the %d hardware threads)", hw);
    std::printf("\n  work split: the calling thread's CPU per step is 1/%.2f of the 1-thread step's\n", split);
  }
}

}  // namespace s2c::app
