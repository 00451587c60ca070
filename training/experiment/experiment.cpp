#include "training/experiment/experiment.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/hash.h"
#include "backend/base/paths.h"
#include "backend/base/progress.h"
#include "backend/base/thread_pool.h"
#include "backend/console/methods.h"
#include "backend/filter/learned.h"
#include "backend/nn/checkpoint.h"
#include "backend/sim/trajectory.h"
#include "backend/sim/world.h"
#include "training/arena/arena.h"
#include "training/eval/curves.h"
#include "training/eval/games.h"
#include "training/eval/report.h"
#include "training/ppo/trainer.h"
#include "training/safe/method.h"
#include "training/synthesis/synthesizer.h"

namespace s2c::experiment {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <class T>
std::string yaml(T v) {
  return config::to_yaml(v);
}

// A stage folder keyed by the hash of its inputs: a folder made from other
// inputs is cleared; the same inputs keep whatever was done (finished or
// resumable).
void prepare_stage(const std::string& dir, const std::string& hash) {
  const std::string f = dir + "/inputs.sha";
  if (file_exists(f) && read_file(f) != hash) {
    std::fprintf(stderr, "experiment: inputs of %s changed, redoing it\n", dir.c_str());
    fs::remove_all(dir);
  }
  make_dirs(dir);
  write_file_atomic(f, hash);
}

bool stage_matches(const std::string& dir, const std::string& hash) {
  const std::string f = dir + "/inputs.sha";
  return file_exists(f) && read_file(f) == hash;
}

std::string file_sha(const std::string& path) { return sha256_hex(read_file(path)); }

// The model files every stage simulates: a changed robot or field template
// invalidates cached stages like a changed config key does.
std::string model_assets_hash() {
  std::vector<std::string> files = {asset_path("world/field.xml")};
  for (const auto& f : fs::directory_iterator(asset_path("robots")))
    if (f.path().extension() == ".xml") files.push_back(f.path().string());
  std::sort(files.begin() + 1, files.end());
  std::string all;
  for (const auto& f : files) all += fs::path(f).filename().string() + "\n" + read_file(f);
  return "models " + sha256_hex(all) + "\n";
}

struct Entry {
  eval::Player id;
  std::array<std::shared_ptr<const policy::TaskPolicy>, 2> seat;
  bool filtered = false;
  std::string checkpoint;  // selected.ckpt
};

class Experiment {
 public:
  explicit Experiment(const ExperimentSetup& s) : s_(s), e_(s.experiment), dir_(s.out_dir) {
    if (e_.methods.empty()) throw InputError("config: experiment.methods is empty");
    if (e_.seeds.empty()) throw InputError("config: experiment.seeds is empty");
    for (const auto& f : e_.filtered)
      if (std::find(e_.methods.begin(), e_.methods.end(), f) == e_.methods.end())
        throw InputError(bad_value("config", "experiment.filtered", f,
                                   "a filtered variant needs its method in experiment.methods"));
    uses_filter_ = !e_.filtered.empty() ||
                   std::find(e_.methods.begin(), e_.methods.end(), "s2c") != e_.methods.end();
    if (uses_filter_ && s.sim.player0 != s.sim.player1)
      throw InputError(bad_value("config", "sim.player1", s.sim.player1,
                                 "the experiment synthesizes one filter for both seats: use the same "
                                 "robot model as sim.player0 (" + s.sim.player0 + ")"));
  }

  ExperimentResult run() {
    auto t0 = Clock::now();
    make_dirs(dir_);
    write_file_atomic(dir_ + "/config.yaml", s_.config_yaml);
    if (uses_filter_) stage1();
    std::vector<eval::GameResults> results;
    for (const auto& v : e_.variants) {
      stage2(v);
      results.push_back(tournament(v));
      if (e_.deploy) deploy(v);
      if (e_.render) record_game(v);
    }
    report(results);
    res_.seconds = since(t0);
    nlohmann::json j;
    j["seconds"] = res_.seconds;
    for (auto& st : res_.stages)
      j["stages"].push_back({{"stage", st.stage}, {"seconds", st.seconds}, {"cached", st.cached}});
    j["report"] = res_.report_dir;
    write_file_atomic(dir_ + "/experiment.json", j.dump(2) + "\n");
    return res_;
  }

 private:
  game::Rules rules_for(const std::string& variant) const {
    game::Rules r = s_.game;
    r.variant = variant;
    return r;
  }

  void stage1() {
    auto t0 = Clock::now();
    const std::string dir = dir_ + "/stage1";
    synthesis::SynthesisSetup ss;
    ss.rules = rules_for(e_.variants.front());
    ss.sim = s_.sim;
    ss.cfg = s_.synthesis;
    ss.out_dir = dir;
    ss.config_yaml = "stage 1\n" + model_assets_hash() + yaml(ss.rules) + yaml(ss.sim) + yaml(ss.cfg);
    const std::string hash = sha256_hex(ss.config_yaml);
    bool cached = stage_matches(dir, hash) && file_exists(dir + "/synthesis.json");
    if (!cached) {
      prepare_stage(dir, hash);
      ss.resume = file_exists(dir + "/state.ckpt");
      std::fprintf(stderr, "experiment: stage 1, synthesizing the safety filter\n");
      synthesis::synthesize(ss);
    }
    filter_dir_ = dir + "/filter";
    filter_hash_ = file_sha(filter_dir_ + "/networks.ckpt");
    res_.stages.push_back({"stage 1: filter synthesis", since(t0), cached});
  }

  std::string run_dir(const std::string& v, const std::string& m, int seed) const {
    return dir_ + "/stage2/" + v + "/" + m + "/seed" + std::to_string(seed);
  }

  void stage2(const std::string& v) {
    for (const auto& m : e_.methods)
      for (int seed : e_.seeds) {
        auto t0 = Clock::now();
        ppo::TrainSetup ts;
        ts.rules = rules_for(v);
        ts.sim = s_.sim;
        ts.train = s_.train;
        ts.train.method = m;
        ts.train.seed = seed;
        ts.filter = s_.filter;
        // Only this method's own settings enter its hash.
        ppo::TrainConfig hashed = ts.train;
        hashed.filter.clear();
        safe::MethodsConfig defaults;
        if (m != "nom") hashed.methods.nom = defaults.nom;
        if (m != "lag") hashed.methods.lag = defaults.lag;
        if (m != "cpo") hashed.methods.cpo = defaults.cpo;
        std::string inputs = "stage 2\n" + model_assets_hash() + yaml(ts.rules) + yaml(ts.sim) + yaml(hashed);
        if (m == "s2c") {
          inputs += "filter " + filter_hash_ + "\n" + yaml(s_.filter);
          ts.train.filter = filter_dir_;
        }
        const std::string dir = run_dir(v, m, seed), hash = sha256_hex(inputs);
        bool cached = stage_matches(dir, hash) && file_exists(dir + "/train.json");
        if (!cached) {
          prepare_stage(dir, hash);
          ts.out_dir = dir;
          ts.config_yaml = inputs;
          ts.resume = file_exists(dir + "/state.ckpt");
          std::fprintf(stderr, "experiment: stage 2, %s game, %s seed %d\n", v.c_str(), m.c_str(), seed);
          ppo::train(ts);
        }
        res_.stages.push_back({"stage 2: " + v + " " + m + " seed " + std::to_string(seed), since(t0), cached});
      }
  }

  std::vector<Entry> pool(const std::string& v) const {
    std::vector<Entry> out;
    auto load = [&](const std::string& method, int seed, bool filtered, const std::string& name) {
      Entry e;
      e.id = {name, seed};
      e.filtered = filtered;
      e.checkpoint = run_dir(v, method, seed) + "/selected.ckpt";
      auto ck = nn::Checkpoint::load(e.checkpoint);
      for (int p = 0; p < 2; ++p)
        e.seat[size_t(p)] = std::make_shared<policy::TaskPolicy>(
            policy::TaskPolicy::load(ck, "seat" + std::to_string(p)));
      out.push_back(std::move(e));
    };
    for (const auto& m : e_.methods)
      for (int seed : e_.seeds) load(m, seed, m == "s2c", m);
    for (const auto& m : e_.filtered)
      for (int seed : e_.seeds) load(m, seed, true, m + "+f");
    return out;
  }

  std::shared_ptr<const filter::SafetyFilter> the_filter() {
    if (!filter_) {
      filter::FilterMeta want;
      want.robot = s_.sim.player0;
      filter_ = filter::load_filter(filter_dir_, s_.filter, want);
    }
    return filter_;
  }

  arena::Player player(const Entry& e, int seat) {
    arena::Player p;
    p.label = eval::player_label(e.id);
    p.policy = e.seat[size_t(seat)];
    if (e.filtered) p.filter = the_filter();
    return p;
  }

  static eval::Side side(int seat_winner, int row_seat) {
    if (seat_winner < 0) return eval::Side::none;
    return seat_winner == row_seat ? eval::Side::row : eval::Side::col;
  }

  eval::GameResults tournament(const std::string& v) {
    auto t0 = Clock::now();
    const std::string dir = dir_ + "/tournament/" + v;
    auto players = pool(v);
    // The folder is keyed by the settings; each (pair, seat) job by the two
    // players' checkpoints too, so retraining one method redoes only its games.
    const std::string settings = "tournament\n" + model_assets_hash() + yaml(rules_for(v)) + yaml(s_.sim) + yaml(s_.filter) +
                                 "filter " + filter_hash_ + "\ngames " + std::to_string(e_.games_per_cell) +
                                 " seed " + std::to_string(e_.tournament_seed) + "\n";
    std::vector<std::string> player_key;
    std::string inputs = settings;
    for (const auto& p : players) {
      player_key.push_back(eval::player_label(p.id) + (p.filtered ? " filtered " : " ") + file_sha(p.checkpoint));
      inputs += player_key.back() + "\n";
    }
    const std::string hash = sha256_hex(inputs), settings_hash = sha256_hex(settings);
    const bool complete = stage_matches(dir, settings_hash) && file_exists(dir + "/games.csv") &&
                          file_exists(dir + "/pool.sha") && read_file(dir + "/pool.sha") == hash;
    std::vector<eval::GameRecord> all;
    if (complete) {
      all = eval::read_games(dir + "/games.csv");
    } else {
      prepare_stage(dir, settings_hash);
      make_dirs(dir + "/jobs");
      auto world = sim::World::build(s_.sim, rules_for(v));
      ThreadPool pool(s_.train.ppo.threads);
      const int P = int(players.size());
      const long jobs = long(P) * (P - 1);
      Progress prog("tournament " + v, jobs, "jobs");
      long done = 0;
      std::vector<std::string> used;
      for (int i = 0; i < P; ++i)
        for (int j = i + 1; j < P; ++j)
          for (int seat = 0; seat < 2; ++seat) {
            // Row player i sits in `seat`.
            const std::string job =
                dir + "/jobs/" + sha256_hex(player_key[size_t(i)] + "\n" + player_key[size_t(j)] + "\nseat " +
                                            std::to_string(seat)).substr(0, 20) + ".csv";
            used.push_back(job);
            std::vector<eval::GameRecord> games;
            if (file_exists(job)) {
              games = eval::read_games(job);
            } else {
              const Entry& a = players[size_t(i)];
              const Entry& b = players[size_t(j)];
              arena::MatchOptions mo;
              mo.games = e_.games_per_cell;
              mo.seed = uint64_t(e_.tournament_seed);
              mo.parallel = e_.parallel_games;
              auto r = seat == 0 ? arena::play(world, player(a, 0), player(b, 1), mo, &pool)
                                 : arena::play(world, player(b, 0), player(a, 1), mo, &pool);
              for (const auto& g : r) {
                const auto& sm = g.summary;
                eval::GameRecord rec;
                rec.row = a.id;
                rec.col = b.id;
                rec.row_seat = seat;
                rec.episode = g.game;
                rec.start_seed = g.start_seed;
                rec.winner = side(sm.verdict.winner, seat);
                rec.cause = game::cause_name(sm.verdict.cause);
                rec.fault = side(sm.verdict.fault, seat);
                rec.row_violation = sm.violated[size_t(seat)];
                rec.col_violation = sm.violated[size_t(1 - seat)];
                rec.row_interventions = sm.interventions[size_t(seat)];
                rec.col_interventions = sm.interventions[size_t(1 - seat)];
                rec.steps = sm.steps;
                games.push_back(rec);
              }
              eval::write_games(job, games);
            }
            all.insert(all.end(), games.begin(), games.end());
            prog.update(++done);
          }
      prog.finish();
      // Jobs of players no longer in the pool.
      for (const auto& f : fs::directory_iterator(dir + "/jobs"))
        if (std::find(used.begin(), used.end(), f.path().string()) == used.end()) fs::remove(f.path());
      all = eval::merge_games({eval::GameSource{dir + "/jobs", all}});
      eval::write_games(dir + "/games.csv", all);
      write_file_atomic(dir + "/pool.sha", hash);
    }
    res_.stages.push_back({"tournament: " + v, since(t0), complete});
    eval::GameResults gr;
    gr.game = v;
    gr.games = std::move(all);
    gr.source = dir + "/games.csv";
    for (const auto& m : e_.methods)
      for (int seed : e_.seeds) {
        std::string log = run_dir(v, m, seed) + "/log.csv";
        if (file_exists(log)) gr.curves.push_back(eval::read_training_curve(log, m, seed));
      }
    return gr;
  }

  void deploy(const std::string& v) {
    const std::string dir = dir_ + "/deploy/" + v, tmp = dir + ".tmp";
    fs::remove_all(tmp);
    make_dirs(tmp + "/policies");
    make_dirs(tmp + "/filter");
    console::DeployManifest man;
    man.robot = s_.sim.player0;
    man.opponent = s_.sim.player1;
    man.variant = v;
    const int seed = e_.seeds.front();
    auto add = [&](const std::string& method, const std::string& name, bool filtered) {
      const std::string rel = "policies/" + name + ".ckpt";
      write_file_atomic(tmp + "/" + rel, read_file(run_dir(v, method, seed) + "/selected.ckpt"));
      man.methods.push_back({name, rel, filtered});
    };
    for (const auto& m : e_.methods) add(m, m, m == "s2c");
    for (const auto& m : e_.filtered) add(m, m + "+f", true);
    if (uses_filter_)
      for (const char* f : {"networks.ckpt", "filter.yaml"})
        write_file_atomic(tmp + "/filter/" + f, read_file(filter_dir_ + "/" + f));
    console::write_manifest(tmp, man);
    replace_dir_atomic(tmp, dir);  // the old folder or the new one at `dir`, whatever happens
    res_.deploy_dirs.push_back(dir);
  }

  // One S2C game (first seed, player 0) against the first other method, recorded
  // for `s2c render --trajectory` (the app renders it to video).
  void record_game(const std::string& v) {
    if (std::find(e_.methods.begin(), e_.methods.end(), "s2c") == e_.methods.end()) return;
    auto players = pool(v);
    const Entry* s2c = nullptr;
    const Entry* other = nullptr;
    for (const auto& p : players) {
      if (!s2c && p.id.method == "s2c") s2c = &p;
      else if (!other && p.id.method != "s2c") other = &p;
    }
    if (!s2c) return;
    if (!other) other = s2c;
    auto world = sim::World::build(s_.sim, rules_for(v));
    make_dirs(dir_ + "/videos");
    const std::string path = dir_ + "/videos/s2c_" + v + ".csv";
    sim::TrajectoryCsv csv(path, *world, true);
    arena::MatchOptions mo;
    mo.games = 1;
    mo.seed = uint64_t(e_.tournament_seed);
    mo.observer = [&](int, const sim::Env& env, const float* x0, const float* x1, const filter::Decision* d) {
      sim::FilterColumns fc;
      if (d) fc = {int(d->mode), d->q_hat, d->value, d->threshold, d->correction};
      csv.step(0, env, x0, x1, d ? &fc : nullptr);
    };
    mo.on_end = [&](int, const sim::EpisodeSummary& sum) { csv.end(0, sum); };
    ThreadPool pool(1);
    arena::play(world, player(*s2c, 0), player(*other, 1), mo, &pool);
    res_.trajectories.push_back(path);
  }

  void report(const std::vector<eval::GameResults>& results) {
    auto t0 = Clock::now();
    eval::ReportInput in;
    in.title = e_.title;
    std::ostringstream st;
    st << "Command: `" << s_.command << "`\n\n";
    st << "| setting | value |\n|---|---|\n";
    std::string games, methods, seeds;
    for (auto& v : e_.variants) games += (games.empty() ? "" : ", ") + v;
    for (auto& m : e_.methods) methods += (methods.empty() ? "" : ", ") + safe::display_name(m);
    for (auto& m : e_.filtered) methods += ", " + safe::display_name(m + "+f");
    for (int k : e_.seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(k);
    st << "| games | " << games << " |\n| robots | " << s_.sim.player0 << " vs " << s_.sim.player1
       << " |\n| methods | " << methods << " |\n| seeds | " << seeds << " |\n";
    st << "| stage 1 | " << s_.synthesis.env_steps << " env steps, critic " << s_.synthesis.critic_hidden.size()
       << " hidden layers, discounts";
    for (double g : s_.synthesis.gammas) st << " " << g;
    st << " |\n| stage 2 | " << s_.train.ppo.iterations << " iterations x " << s_.train.ppo.num_envs
       << " games x " << s_.train.ppo.rollout_steps << " steps, pool p = " << s_.train.pool.prob << " |\n";
    st << "| filter | " << s_.filter.kind << " (search " << s_.filter.search << ", kappa " << s_.filter.kappa
       << ", eta " << s_.filter.eta << ", N " << s_.filter.steps << ", M " << s_.filter.bisections
       << ", epsilon " << s_.filter.epsilon
       << ") |\n| tournament | " << e_.games_per_cell << " games per pair and seat, start seed "
       << e_.tournament_seed << " |\n\n";
    st << "Time per stage (this run; cached stages took no time):\n\n| stage | seconds | cached |\n|---|---|---|\n";
    for (auto& s : res_.stages) st << "| " << s.stage << " | " << Progress::num(s.seconds) << " | " << (s.cached ? "yes" : "") << " |\n";
    in.setup = st.str();
    in.results = results;
    eval::ReportOptions ro;
    ro.bootstrap.replicates = e_.bootstrap;
    ro.bootstrap.seed = uint64_t(e_.tournament_seed);
    ro.bootstrap.threads = s_.train.ppo.threads;
    ro.figures = e_.figures;
    eval::write_report(in, ro, dir_ + "/report");
    res_.report_dir = dir_ + "/report";
    res_.stages.push_back({"report", since(t0), false});
  }

  const ExperimentSetup& s_;
  const ExperimentConfig& e_;
  std::string dir_;
  bool uses_filter_ = false;
  std::string filter_dir_, filter_hash_;
  std::shared_ptr<const filter::SafetyFilter> filter_;
  ExperimentResult res_;
};

}  // namespace

ExperimentResult run_experiment(const ExperimentSetup& setup) {
  Experiment e(setup);
  return e.run();
}

}  // namespace s2c::experiment
