#include "training/experiment/plan.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "backend/base/error.h"
#include "training/experiment/ablations.h"

namespace s2c::experiment {

namespace {

using Json = nlohmann::json;

bool uses_filter(const ExperimentConfig& e) {
  return std::find(e.methods.begin(), e.methods.end(), "s2c") != e.methods.end() || !e.filtered.empty() ||
         !e.ablations.empty();
}

WorkItem item(std::string stage, std::string label, double units, double fixed_times = 1,
              std::vector<std::pair<std::string, double>> priced_as = {}) {
  WorkItem w;
  w.stage = std::move(stage);
  w.label = std::move(label);
  w.units = units;
  w.fixed_times = fixed_times;
  w.priced_as = std::move(priced_as);
  return w;
}

}  // namespace

std::vector<WorkStage> experiment_work(const ExperimentSetup& s) {
  const ExperimentConfig& e = s.experiment;
  const auto ablations = parse_ablations(e.ablations);
  const double seeds = double(e.seeds.size());
  const double members = double(e.methods.size() + e.filtered.size()) * seeds;  // the pool of each game
  const double run_units = double(s.train.ppo.iterations) * s.train.ppo.num_envs * s.train.ppo.rollout_steps;
  std::vector<WorkStage> out;

  if (uses_filter(e)) {
    // A synthesis: its stepping (environment steps and gradient updates),
    // then its evaluations (one per eval_every steps), on the same rank.
    WorkStage st{"stage 1", "stage 1", "environment steps", true, false, {}};
    WorkStage ev{"stage 1 evaluations", "stage 1 evaluation", "evaluations", true, false, {}};
    const double evaluations = std::max<double>(1, std::floor(double(s.synthesis.env_steps) / s.synthesis.eval_every));
    st.items.push_back(item("stage 1", "filter synthesis", double(s.synthesis.env_steps)));
    ev.items.push_back(item("stage 1 evaluation", "filter synthesis", evaluations, 0));
    for (const auto& a : ablations)
      if (a.own_filter()) {
        st.items.push_back(item("stage 1", "filter synthesis (" + a.id + ")", double(s.synthesis.env_steps)));
        ev.items.push_back(item("stage 1 evaluation", "filter synthesis (" + a.id + ")", evaluations, 0));
      }
    if (st.items.size() == 1) st.data_parallel = s.synthesis.shards;
    out.push_back(std::move(st));
    out.push_back(std::move(ev));
  }

  // Checkpoint selection (train.select): each seat's snapshots play the
  // reference set, select.games games each; the measuring runs skip it.
  const ppo::TrainConfig& tc = s.train;
  const int64_t candidates = (tc.ppo.iterations + tc.checkpoint_every - 1) / tc.checkpoint_every;
  const double references = double(std::min<int64_t>(tc.select.snapshots, candidates) + int64_t(tc.select.scripted.size()));
  const double selection_games = tc.select.games > 0 ? 2.0 * double(candidates) * references * tc.select.games : 0.0;
  WorkStage runs{"stage 2", "stage 2", "game steps", true, false, {}};
  for (const auto& v : e.variants) {
    for (const auto& m : e.methods)
      for (int seed : e.seeds)
        runs.items.push_back(item("stage 2 " + m, v + " " + m + " seed " + std::to_string(seed), run_units, 1,
                                  {{"tournament", selection_games}}));
    for (const auto& a : ablations)
      for (int seed : e.seeds)
        runs.items.push_back(item("stage 2 s2c", v + " " + a.id + " seed " + std::to_string(seed), run_units, 1,
                                  {{"tournament", selection_games}}));
  }
  runs.data_parallel = s.train.ppo.shards;
  runs.every_item = true;
  runs.jobs = e.jobs;
  out.push_back(std::move(runs));

  for (const auto& v : e.variants) {
    // Every ordered pair of pool members, each seat's games in one cell.
    WorkStage t{"tournament: " + v, "tournament", "games", true, true, {}};
    const int64_t cells = int64_t(members) * (int64_t(members) - 1);
    for (int64_t c = 0; c < cells; ++c) t.items.push_back(item("tournament", "cell", double(e.games_per_cell)));
    out.push_back(std::move(t));
    if (!ablations.empty()) {
      // Priced as tournament games; on rank 0.
      WorkStage a{"ablations: " + v, "tournament", "games", false, true, {}};
      a.items.push_back(
          item("tournament", "ablation games", double(ablations.size()) * seeds * members * 2 * e.games_per_cell));
      out.push_back(std::move(a));
    }
    if (!e.transfer.empty())
      out.push_back({"transfer: " + v, "transfer", "games", false, true,
                     {item("transfer", "transfer games", members * 2 * double(e.transfer.size()) * e.transfer_games)}});
    if (!e.unseen.empty())
      out.push_back({"unseen: " + v, "unseen", "games", false, true,
                     {item("unseen", "unseen games", members * 2 * double(e.unseen.size()) * e.unseen_games)}});
    if (e.exploit_budget > 0) {
      WorkStage b{"best responses: " + v, "best responses", "game steps", true, true, {}};
      const double units =
          2.0 * double(e.exploit_budget) * s.train.ppo.num_envs * s.train.ppo.rollout_steps;
      for (int64_t m = 0; m < int64_t(members); ++m) b.items.push_back(item("best responses", "pool member", units));
      b.jobs = e.jobs;
      out.push_back(std::move(b));
    }
  }
  out.push_back({"report", "report", "bootstrap replicates", false, true, {item("report", "report", double(e.bootstrap))}});
  return out;
}

ExperimentSetup scaled_setup(const ExperimentSetup& s, int k, int max_games, int threads) {
  ExperimentSetup t = s;
  ExperimentConfig& e = t.experiment;
  const ExperimentConfig& c = s.experiment;
  // k times a small count (at most the config's own).
  auto small = [k](int64_t configured, int64_t base) { return std::max<int64_t>(1, std::min(configured, base)) * k; };
  e.seeds.resize(1);
  e.ablations.clear();  // priced from the s2c run and the tournament's games
  e.figures = e.render = e.deploy = false;
  e.jobs = 1;  // each item's cost alone; predict() shares the cores among experiment.jobs
  e.games_per_cell = int(small(c.games_per_cell, 2));
  e.transfer_games = int(small(c.transfer_games, 1));
  e.unseen_games = int(small(c.unseen_games, 1));
  if (c.exploit_budget > 0) {
    e.exploit_budget = small(c.exploit_budget, 1);
    e.exploit_games = int(small(c.exploit_games, 2));
  }
  e.bootstrap = int(small(c.bootstrap, 10));

  // Stage 1: 16 k vector steps of all its parallel games (the gradient
  // updates per environment step stay the config's), one evaluation (at the
  // end), warm-up as configured but at most 4 vector steps.
  synthesis::SynthesisConfig& y = t.synthesis;
  y.env_steps = std::min<int64_t>(s.synthesis.env_steps, int64_t(y.num_envs) * 16) * k;
  y.eval_every = int(std::min<int64_t>(y.env_steps, int64_t(1) << 30));
  y.warmup_steps = int(std::min<int64_t>(y.warmup_steps, int64_t(y.num_envs) * 4));
  y.patience = 0;
  y.threads = threads;
  y.shards = 1;

  // Stage 2: 2 k iterations, one snapshot (the last) in every run.
  ppo::PpoConfig& p = t.train.ppo;
  p.num_envs = std::min(p.num_envs, max_games);
  p.minibatches = std::min(p.minibatches, p.num_envs);
  p.iterations = small(s.train.ppo.iterations, 2);
  p.threads = threads;
  p.shards = 1;
  t.train.checkpoint_every = int(4 * p.iterations + 4);
  t.train.pool.add_every = int(p.iterations);
  t.train.select.games = 0;  // priced as tournament games (experiment_work)
  return t;
}

namespace {

// The seconds of the stage named `name` (stage 2: "stage 2: " + label).
double stage_seconds(const std::vector<StageTime>& times, const std::string& name) {
  double sum = 0;
  bool found = false;
  for (const auto& t : times)
    if (t.stage == name || t.stage.rfind(name + ":", 0) == 0) sum += t.seconds, found = true;
  return found ? sum : -1;
}

// Per stage kind: (units, seconds) of one item, from a work list and its times.
std::map<std::string, std::pair<double, double>> per_kind(const std::vector<WorkStage>& work,
                                                          const std::vector<StageTime>& times) {
  std::map<std::string, std::pair<double, double>> out;
  for (const auto& st : work) {
    if (st.items.empty()) continue;
    if (st.name == "stage 2") {
      // One stage time per run: the first run of each method stands for it.
      for (const auto& it : st.items) {
        if (out.count(it.stage)) continue;
        const double sec = stage_seconds(times, "stage 2: " + it.label);
        if (sec >= 0) out[it.stage] = {it.units, sec};
      }
      continue;
    }
    double sec = stage_seconds(times, st.name);
    if (sec < 0) continue;
    double units = 0;
    for (const auto& it : st.items) units += it.units;
    if (st.name.rfind("stage 1", 0) == 0) units /= double(st.items.size()), sec /= double(st.items.size());
    auto& o = out[st.kind];
    o.first += units;  // several games: the kinds of each add up
    o.second += sec;
  }
  return out;
}

}  // namespace

std::vector<StageTime> split_stage1(std::vector<StageTime> times, double stepping_seconds) {
  if (stepping_seconds < 0) return times;
  for (size_t i = 0; i < times.size(); ++i)
    if (times[i].stage.rfind("stage 1:", 0) == 0) {
      const double whole = times[i].seconds;
      const double stepping = std::min(whole, stepping_seconds);
      times[i].seconds = stepping;
      times.insert(times.begin() + long(i) + 1, StageTime{"stage 1 evaluations", whole - stepping, times[i].cached});
      break;
    }
  return times;
}

CostProfile fit_profile(const std::vector<WorkStage>& small_work, const std::vector<StageTime>& small,
                        const std::vector<WorkStage>& large_work, const std::vector<StageTime>& large,
                        const std::vector<StageTime>& large_two_threads) {
  const auto a = per_kind(small_work, small), b = per_kind(large_work, large),
             b2 = per_kind(large_work, large_two_threads);
  CostProfile p;
  for (const auto& [kind, pa] : a) {
    auto ib = b.find(kind);
    if (ib == b.end()) continue;
    const auto [ua, ta] = pa;
    const auto [ub, tb] = ib->second;
    StageCost c;
    if (ub > ua) c.per_unit = std::max(0.0, (tb - ta) / (ub - ua));
    if (c.per_unit == 0 && ub > 0) c.per_unit = tb / ub;  // no growth seen: all of it per unit, the safe side
    c.fixed = std::max(0.0, tb - c.per_unit * ub);
    auto i2 = b2.find(kind);
    if (i2 != b2.end() && tb > 0) c.serial = std::clamp(2.0 * i2->second.second / tb - 1.0, 0.0, 1.0);
    p[kind] = c;
  }
  return p;
}

// Amdahl on `cores` (>= 1) cores.
static double amdahl(double serial, double cores) {
  const double s = std::clamp(serial, 0.0, 1.0);
  return s + (1.0 - s) / cores;
}

double thread_factor(double serial, int threads) { return amdahl(serial, double(std::max(1, threads))); }

double shared_factor(double serial, int threads, int jobs) {
  if (jobs <= 1) return thread_factor(serial, threads);
  const double cores = double(std::max(1, threads)) / double(jobs);  // a job's share of the cores
  return cores < 1 ? 1.0 / cores : amdahl(serial, cores);
}

double round_robin_makespan(const std::vector<double>& seconds, int ranks) {
  std::vector<double> load(size_t(std::max(1, ranks)), 0.0);
  for (size_t i = 0; i < seconds.size(); ++i) load[i % load.size()] += seconds[i];
  return load.empty() ? 0.0 : *std::max_element(load.begin(), load.end());
}

Plan predict(const std::vector<WorkStage>& work, const CostProfile& profile, const Cluster& cluster) {
  Plan plan;
  // The kind's cost, or nullptr (and the kind noted once as missing).
  auto cost = [&](const std::string& kind) -> const StageCost* {
    auto c = profile.find(kind);
    if (c != profile.end()) return &c->second;
    if (std::find(plan.missing.begin(), plan.missing.end(), kind) == plan.missing.end()) plan.missing.push_back(kind);
    return nullptr;
  };
  for (const auto& st : work) {
    StagePlan sp;
    sp.name = st.name;
    sp.items = st.items.size();
    std::vector<double> secs;
    double once = 0, once_factor = 1;  // a stage's fixed cost paid once (one thread), its thread factor
    const int jobs = cluster.nodes <= 1 && st.spread ? std::max(1, st.jobs) : 1;  // items at once on a rank
    for (const auto& it : st.items) {
      const StageCost* c = cost(it.stage);
      if (!c) {
        secs.push_back(0);
        continue;
      }
      const double f = shared_factor(c->serial, cluster.cores, jobs);
      double core = c->per_unit * it.units;
      if (!st.fixed_once) core += c->fixed * it.fixed_times;
      else if (c->fixed > once) once = c->fixed, once_factor = f;
      for (const auto& [kind, units] : it.priced_as)
        if (units > 0)
          if (const StageCost* o = cost(kind)) core += o->per_unit * units;
      sp.core_seconds += core;
      secs.push_back(core * f);
    }
    sp.core_seconds += once;
    const int ranks = st.spread ? std::max(1, cluster.nodes) : 1;
    // Data-parallel items split over ranks that divide their shards, one
    // item after another (a lone one, or every one).
    const bool split = (st.every_item || st.items.size() == 1) && !st.items.empty() && st.data_parallel > 1 &&
                       ranks > 1 && st.data_parallel % ranks == 0;
    double total = 0;
    for (double x : secs) total += x;
    sp.ranks_busy = split ? ranks : int(std::min<size_t>(size_t(ranks), std::max<size_t>(1, st.items.size())));
    sp.wall_seconds = once * once_factor + (split ? total / ranks : round_robin_makespan(secs, ranks * jobs));
    plan.wall_seconds += sp.wall_seconds;
    plan.stages.push_back(std::move(sp));
  }
  return plan;
}

std::string profile_json(const CostProfile& p, const std::string& config_name) {
  Json j;
  j["format"] = "s2c plan profile 1";
  j["config"] = config_name;
  Json kinds = Json::object();
  for (const auto& [k, c] : p) kinds[k] = {{"fixed_s", c.fixed}, {"per_unit_s", c.per_unit}, {"serial", c.serial}};
  j["stages"] = kinds;
  return j.dump(1) + "\n";
}

CostProfile parse_profile(const std::string& text, const std::string& where) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const std::exception&) {
    throw_input(where, "profile", text.substr(0, 40), "JSON written by `s2c plan --save-profile`");
  }
  if (!j.is_object() || j.value("format", "") != "s2c plan profile 1")
    throw_input(where, "format", j.is_object() ? j.value("format", "") : "", "'s2c plan profile 1'");
  if (!j.contains("stages") || !j["stages"].is_object())
    throw_input(where, "stages", "", "an object of stage kinds");
  CostProfile p;
  for (const auto& [k, v] : j["stages"].items()) {
    StageCost c;
    for (const auto& [field, dst] : {std::pair<const char*, double*>{"fixed_s", &c.fixed},
                                     {"per_unit_s", &c.per_unit}, {"serial", &c.serial}}) {
      if (!v.contains(field) || !v[field].is_number() || !std::isfinite(v[field].get<double>()) ||
          v[field].get<double>() < 0)
        throw_input(where, "stages." + k + "." + field, v.contains(field) ? v[field].dump() : "",
                    "a number >= 0");
      *dst = v[field].get<double>();
    }
    if (c.serial > 1) throw_input(where, "stages." + k + ".serial", std::to_string(c.serial), "a share in [0, 1]");
    p[k] = c;
  }
  return p;
}

}  // namespace s2c::experiment
