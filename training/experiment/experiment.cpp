#include "training/experiment/experiment.h"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>
#include <tuple>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/hash.h"
#include "backend/base/paths.h"
#include "backend/base/progress.h"
#include "backend/base/thread_pool.h"
#include "backend/dist/dist.h"
#include "backend/dist/pack.h"
#include "backend/policy/manifest.h"
#include "backend/filter/learned.h"
#include "backend/nn/checkpoint.h"
#include "backend/sim/controllers.h"
#include "backend/sim/trajectory.h"
#include "backend/sim/world.h"
#include "training/arena/arena.h"
#include "training/eval/curves.h"
#include "training/eval/games.h"
#include "training/eval/report.h"
#include "training/eval/transfer.h"
#include "training/experiment/ablations.h"
#include "training/exploit/exploit.h"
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

// A stage-2 training config as hashed (ppo::without_new_defaults: keys added
// after runs were cached count only when not at their default).
std::string train_yaml(const ppo::TrainConfig& t) { return ppo::without_new_defaults(yaml(t)); }

// The simulation settings a stage depends on: all of them, except that of
// `sim.robots` only the sections of the models the stage simulates count (a
// new walker default must not retrain a planar experiment).
std::string sim_inputs(const sim::SimConfig& sc, std::vector<std::string> models) {
  std::istringstream in(yaml(sc));
  std::string out, line;
  size_t skip_deeper = std::string::npos;  // inside `robots:`, indented deeper than this
  while (std::getline(in, line)) {
    const size_t ind = line.find_first_not_of(' ');
    if (skip_deeper != std::string::npos) {
      if (ind == std::string::npos || ind > skip_deeper) continue;
      skip_deeper = std::string::npos;
    }
    if (ind != std::string::npos && line.compare(ind, 7, "robots:") == 0) {
      skip_deeper = ind;
      continue;
    }
    out += line + "\n";
  }
  std::sort(models.begin(), models.end());
  models.erase(std::unique(models.begin(), models.end()), models.end());
  for (const auto& m : models) {
    out += "robot " + m + "\n";
    if (m == "go2") out += yaml(sc.robots.go2);
    else if (m == "go2walk") out += yaml(sc.robots.go2walk) + yaml(sc.robots.go2);
    else if (m == "planar") out += yaml(sc.robots.planar);
    else if (m == "human") out += yaml(sc.robots.human);
    else out += yaml(sc.robots);  // a model this function does not know: every section counts
  }
  return out;
}

// Message tags between rank 0 and the other ranks (backend/dist).
constexpr int kTagWork = 11;    // rank 0 -> rank r: the inputs of r's work items
constexpr int kTagResult = 12;  // rank r -> rank 0: one finished (or failed) item
constexpr int kTagGo = 13;      // rank 0 -> rank r: a broadcast follows

// A broadcast from rank 0 (every rank calls it). The other ranks first wait
// for rank 0's word polling with pauses: blocked in MPI they would spin a
// core, which rank 0's threads need while it works alone (a rank-0 stage,
// rank 0's share of the items).
void root_broadcast(std::string& bytes) {
  if (dist::rank() == 0) {
    for (int r = 1; r < dist::size(); ++r) dist::send(r, kTagGo, std::string());
  } else {
    while (!dist::waiting(kTagGo)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    dist::recv(0, kTagGo);
  }
  dist::broadcast(bytes);
}

// Tests of the failure path (tests/mpi): S2C_EXPERIMENT_FAULT=LABEL makes the
// rank that runs the distributed item LABEL (e.g. "symmetric et seed 1") fail
// with an error; LABEL:kill makes it die by SIGKILL instead, like a lost node.
void fault_hook(const std::string& label) {
  const char* f = std::getenv("S2C_EXPERIMENT_FAULT");
  if (!f) return;
  const std::string fault = f;
  if (fault == label + ":kill") std::raise(SIGKILL);
  if (fault == label) throw std::runtime_error("S2C_EXPERIMENT_FAULT names this item");
}

// A folder for this rank's work items (ranks other than 0): removed when the
// experiment ends, however it ends.
struct Scratch {
  std::string dir;
  ~Scratch() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};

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
  // An ablation's player: its own filter (settings or stage-1 networks) and
  // what of it enters the player's key.
  std::shared_ptr<const filter::SafetyFilter> own_filter;
  std::string key_extra;
};

class Experiment {
 public:
  explicit Experiment(const ExperimentSetup& s) : s_(s), e_(s.experiment), dir_(s.out_dir) {
    if (!root()) {
      // Every other rank works in a folder of its own that mirrors the run
      // folder's layout; rank 0 owns the run folder and the cache.
      const std::string base = s.scratch.empty() ? fs::temp_directory_path().string() : s.scratch;
      scratch_.dir = base + "/s2c-experiment-rank" + std::to_string(dist::rank()) + "-" +
                     std::to_string(::getpid());
      dir_ = scratch_.dir;
    }
    if (e_.methods.empty()) throw InputError("config: experiment.methods is empty");
    if (e_.seeds.empty()) throw InputError("config: experiment.seeds is empty");
    for (const auto& f : e_.filtered)
      if (std::find(e_.methods.begin(), e_.methods.end(), f) == e_.methods.end())
        throw InputError(bad_value("config", "experiment.filtered", f,
                                   "a filtered variant needs its method in experiment.methods"));
    for (const auto& b : e_.transfer) {
      auto model = sim::make_robot_model(b, s.sim.robots);
      if (b == s.sim.player0 || model->trained_as() != s.sim.player0 || model->trained_as() != s.sim.player1)
        throw InputError(bad_value("config", "experiment.transfer", b,
                                   "a transfer body must be another robot model that runs what " + s.sim.player0 +
                                       " vs " + s.sim.player1 + " trains (e.g. go2walk for planar)"));
    }
    if (!e_.unseen.empty())
      for (const std::string& name : {s.sim.player0, s.sim.player1}) {
        auto model = sim::make_robot_model(name, s.sim.robots);
        std::vector<double> a(size_t(model->action_dim()));
        if (!model->velocity_action(sim::Measurement{}, game::Vec2{1, 0}, 0, a.data()))
          throw InputError(bad_value("config", "experiment.unseen", e_.unseen.front(),
                                     "scripted opponents need robot models that follow velocities (planar, "
                                     "human); " + name + " cannot: set experiment.unseen: []"));
      }
    ablations_ = parse_ablations(e_.ablations);
    if (!ablations_.empty() && std::find(e_.methods.begin(), e_.methods.end(), "s2c") == e_.methods.end())
      throw InputError(bad_value("config", "experiment.ablations", e_.ablations.front(),
                                 "ablations are compared with full S2C: add s2c to experiment.methods"));
    for (const auto& a : ablations_) require_effect(a, ablation_base());
    uses_filter_ = !e_.filtered.empty() ||
                   std::any_of(e_.methods.begin(), e_.methods.end(), safe::trains_behind_filter);
    if (uses_filter_ && s.sim.player0 != s.sim.player1)
      throw InputError(bad_value("config", "sim.player1", s.sim.player1,
                                 "the experiment synthesizes one filter for both seats: use the same "
                                 "robot model as sim.player0 (" + s.sim.player0 + ")"));
  }

  ExperimentResult run() {
    auto t0 = Clock::now();
    if (!root()) return run_worker();
    make_dirs(dir_);
    write_file_atomic(dir_ + "/config.yaml", s_.config_yaml);
    if (uses_filter_) stage1();
    if (dist::active()) spread_stage2();
    std::vector<eval::GameResults> results;
    for (const auto& v : e_.variants) {
      stage2(v);
      results.push_back(tournament(v));
      if (!ablations_.empty()) ablation_stage(v, results.back().games);
      if (!e_.transfer.empty()) transfer(v);
      if (!e_.unseen.empty()) unseen(v);
      if (e_.exploit_budget > 0) best_responses(v, &results.back());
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
  static bool root() { return dist::rank() == 0; }

  // A rank other than 0: the same stages in the same order, doing the items
  // rank 0 assigns and sending their results back.
  ExperimentResult run_worker() {
    make_dirs(dir_);
    if (uses_filter_) stage1();
    spread_stage2();
    for (const auto& v : e_.variants) {
      tournament_worker(v);
      if (e_.exploit_budget > 0) best_responses(v);
    }
    report_worker();
    return res_;
  }

  // Rank 0 runs `fn` (its result: bytes for every rank); the others wait for
  // it. An error on rank 0 reaches every rank, and all of them stop.
  template <class F>
  std::string on_root(F&& fn) {
    std::string msg;
    if (root()) {
      try {
        msg = "1" + fn();
      } catch (const std::exception& e) {
        if (dist::active()) {
          msg = "0" + std::string(e.what());
          root_broadcast(msg);
          dist::stop_together();
        }
        throw;
      }
    }
    root_broadcast(msg);
    if (msg.empty() || msg[0] != '1') {
      dist::stop_together();
      throw dist::Stopped("experiment: rank " + std::to_string(dist::rank()) + " stops: rank 0 failed: " +
                          (msg.empty() ? std::string("?") : msg.substr(1)));
    }
    return msg.substr(1);
  }

  // The items 0 .. n - 1 that rank 0 finds not done (`done(i)` reads its
  // cache), on every rank, in order.
  template <class Done>
  std::vector<size_t> not_done_on_root(const std::string& stage, size_t n, Done&& done) {
    const std::string todo = on_root([&] {
      std::string t;
      for (size_t i = 0; i < n; ++i)
        if (!done(i)) t += std::to_string(i) + " ";
      return t;
    });
    std::istringstream in(todo);
    std::vector<size_t> out;
    for (size_t i; in >> i;) {
      if (i >= n) throw std::runtime_error("experiment: " + stage + ": rank 0 names item " + std::to_string(i));
      out.push_back(i);
    }
    return out;
  }

  // One work item of a distributed stage: `label` names it in errors.
  struct Item {
    std::string label;
    std::string input;  // bytes rank 0 sends to the rank that does it
  };

  // Spreads the items `todo` (indices into the stage's item list, which every
  // rank can build) over the ranks: the k-th item of `todo` goes to rank
  // k mod K. `work(index, input)` runs an item and returns its result bytes;
  // `save(index, result)` (rank 0) stores it in the run folder as it arrives.
  // Only rank 0 needs `todo` and the inputs; the plan reaches the others.
  // When any item fails, every rank stops with one error naming the stage,
  // the item and the rank (the items that finished are saved: a rerun
  // resumes from them).
  template <class Work, class Save>
  void spread(const std::string& stage, const std::vector<std::pair<size_t, Item>>& todo,
              const std::vector<std::string>& labels, Work&& work, Save&& save) {
    const int K = dist::size(), me = dist::rank();
    // The plan: which items, in which order.
    std::string plan;
    if (root()) {
      dist::Writer w;
      w.u64(todo.size());
      for (const auto& t : todo) w.u64(t.first);
      plan = w.bytes();
    }
    root_broadcast(plan);
    dist::Reader pr(plan, "plan of " + stage);
    std::vector<size_t> ids(size_t(pr.u64()));
    for (auto& id : ids) {
      id = size_t(pr.u64());
      if (id >= labels.size()) throw std::runtime_error("experiment: " + stage + ": plan names item " +
                                                        std::to_string(id) + " of " + std::to_string(labels.size()));
    }
    auto owner = [&](size_t k) { return int(k % size_t(K)); };
    // Inputs: rank 0 sends every other rank its items' inputs before working.
    std::vector<std::string> inputs(ids.size());
    if (root()) {
      for (size_t k = 0; k < ids.size(); ++k)
        if (owner(k) == 0) inputs[k] = todo[k].second.input;
        else dist::send(owner(k), kTagWork, todo[k].second.input);
    } else {
      for (size_t k = 0; k < ids.size(); ++k)
        if (owner(k) == me) inputs[k] = dist::recv(0, kTagWork);
    }
    struct Failure {
      size_t k;
      int rank;
      std::string what;
      bool input = false;
    };
    std::vector<Failure> failures;
    size_t remote = 0, got = 0;
    for (size_t k = 0; k < ids.size(); ++k) remote += owner(k) != 0;
    auto receive = [&](int from_hint) {
      int from = 0;
      std::string msg = dist::recv(from_hint, kTagResult, &from);
      dist::Reader r(msg, "result of " + stage);
      const size_t k = size_t(r.u64());
      const bool ok = r.u64() != 0;
      const double seconds = r.f64();
      std::string body = r.str();
      if (k >= ids.size() || owner(k) != from)
        throw std::runtime_error("experiment: " + stage + ": rank " + std::to_string(from) +
                                 " sent a result of an item it does not own");
      ++got;
      if (!ok) {
        failures.push_back({k, from, body});
        return;
      }
      try {
        save(ids[k], body, seconds);
      } catch (const std::exception& e) {
        failures.push_back({k, 0, std::string("saving its result: ") + e.what()});
      }
    };
    // One of this rank's items: its result (or error) and how long it took.
    struct Outcome {
      bool ok = true, input = false;
      std::string out;
      double seconds = 0;
    };
    auto run_item = [&](size_t k) {
      auto t0 = Clock::now();
      Outcome o;
      try {
        fault_hook(labels[ids[k]]);
        o.out = work(ids[k], inputs[k]);
      } catch (const std::exception& e) {
        o.ok = false;
        o.out = e.what();
        o.input = dynamic_cast<const InputError*>(&e) != nullptr;
      }
      inputs[k].clear();
      o.seconds = since(t0);
      return o;
    };
    std::vector<size_t> mine;
    for (size_t k = 0; k < ids.size(); ++k)
      if (owner(k) == me) mine.push_back(k);
    if (root()) {
      // Rank 0 does its items on a thread of its own while this one (the
      // only one that calls MPI) stores the other ranks' results as they
      // come: a rank's result, a large folder, leaves it only when rank 0
      // receives it, so waiting for rank 0's item would stall that rank.
      // It polls, with pauses, rather than block in MPI, which spins a core.
      std::vector<Outcome> outcomes(mine.size());
      std::atomic<size_t> own_done{0};
      std::thread own([&] {
        for (size_t n = 0; n < mine.size(); ++n) {
          outcomes[n] = run_item(mine[n]);
          ++own_done;
        }
      });
      struct Join {
        std::thread& t;
        ~Join() { t.join(); }
      } join{own};
      size_t saved = 0;
      while (saved < mine.size() || got < remote) {
        bool idle = true;
        for (; saved < own_done.load(); ++saved, idle = false) {
          Outcome& o = outcomes[saved];
          const size_t k = mine[saved];
          if (!o.ok) {
            failures.push_back({k, 0, o.out, o.input});
          } else {
            try {
              save(ids[k], o.out, o.seconds);
            } catch (const std::exception& e) {
              failures.push_back({k, 0, std::string("saving its result: ") + e.what()});
            }
          }
          o.out.clear();
        }
        if (got < remote && dist::waiting(kTagResult)) {
          receive(dist::kAnySource);
          idle = false;
        }
        // A short pause: another rank's eager send of a small result
        // (a tournament cell's CSV) waits for rank 0 to progress MPI, so a
        // 20 ms pause cost each such item ~10 ms (the tournament lost 13 %
        // of its K = 2 speed-up to it; docs/BENCHMARKS.md).
        if (idle) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    } else {
      for (size_t k : mine) {
        const Outcome o = run_item(k);
        dist::Writer w;
        w.u64(k).u64(o.ok ? 1 : 0).f64(o.seconds).str(o.out);
        dist::send(0, kTagResult, w.bytes());
      }
    }
    // The outcome reaches every rank.
    std::string status;
    bool input_error = false;
    if (root() && !failures.empty()) {
      std::sort(failures.begin(), failures.end(), [](const Failure& a, const Failure& b) { return a.k < b.k; });
      const Failure& f = failures.front();
      input_error = f.input;
      status = "experiment: " + stage + " failed: " + labels[ids[f.k]] + " (rank " + std::to_string(f.rank) +
               "): " + f.what;
      if (failures.size() > 1) status += " (and " + std::to_string(failures.size() - 1) + " more item(s))";
      status += "; the items that finished are saved, a rerun resumes";
    }
    root_broadcast(status);
    if (status.empty()) return;
    dist::stop_together();
    if (!root()) throw dist::Stopped(status);
    if (input_error) throw InputError(status);
    throw std::runtime_error(status);
  }
  // What a rank other than 0 needs to do a folder item (spread_folders): the
  // files `files` (paths relative to DIR) it reads, and with `partial` what
  // rank 0 has of the item's folder `dir`, to resume.
  std::string folder_input(const std::string& dir, bool partial, const std::vector<std::string>& files = {}) const {
    dist::Writer w;
    w.str(files.empty() ? std::string() : dist::pack_files(dir_, files));
    w.str(partial ? dist::pack_dir(dir) : std::string());
    return w.bytes();
  }

  // spread() for a stage whose items are folders (a synthesis, a stage-2 run,
  // a best response): `run(i)` does item i in its folder `dir(i)` under this
  // rank's DIR. A rank other than 0 first writes the item's input there
  // (folder_input) and sends the finished folder back, less the files `skip`;
  // rank 0 stores it in its folder, whole or not at all, then calls
  // `stored(i, seconds, from_other_rank)`.
  template <class Dir, class Run, class Stored>
  void spread_folders(const std::string& stage, const std::vector<std::pair<size_t, Item>>& todo,
                      const std::vector<std::string>& labels, Dir&& dir, Run&& run, Stored&& stored,
                      const std::vector<std::string>& skip = {}) {
    spread(
        stage, todo, labels,
        [&](size_t i, const std::string& input) {
          if (root()) {
            run(i);
            return std::string();
          }
          const std::string d = dir(i);
          dist::Reader r(input, "input of " + labels[i]);
          const std::string files = r.str(), partial = r.str();
          if (!files.empty()) dist::unpack_dir(files, dir_);
          fs::remove_all(d);
          if (!partial.empty()) dist::unpack_dir(partial, d);
          run(i);
          std::string pack = dist::pack_dir(d, skip);
          fs::remove_all(d);
          return pack;
        },
        [&](size_t i, const std::string& result, double seconds) {
          if (!result.empty()) store_dir(result, dir(i));  // rank 0's own items are in place
          stored(i, seconds, !result.empty());
        });
  }

  game::Rules rules_for(const std::string& variant) const {
    game::Rules r = s_.game;
    r.variant = variant;
    return r;
  }

  // One stage-1 synthesis: the experiment's filter (DIR/stage1), or that of
  // an ablation that changes the synthesis section (DIR/stage1-ID). Every
  // game uses the one filter: it is synthesized on the first game's rules.
  struct Synthesis {
    std::string sub, what;  // folder under DIR; "" or " (ID)" in messages
    synthesis::SynthesisSetup ss;
    std::string hash;
    std::string *filter_dir = nullptr, *filter_hash = nullptr;  // where its filter goes
    std::string label() const { return "filter synthesis" + what; }
  };

  Synthesis synthesis_item(const std::string& sub, const synthesis::SynthesisConfig& cfg, const std::string& what,
                           std::string& fdir, std::string& fhash) const {
    Synthesis y;
    y.sub = sub;
    y.what = what;
    y.filter_dir = &fdir;
    y.filter_hash = &fhash;
    synthesis::SynthesisSetup& ss = y.ss;
    ss.rules = rules_for(e_.variants.front());
    ss.sim = s_.sim;
    ss.cfg = cfg;
    ss.out_dir = dir_ + "/" + sub;
    ss.config_yaml = "stage 1\n" + model_assets_hash() + yaml(ss.rules) +
                     sim_inputs(ss.sim, {ss.sim.player0, ss.sim.player1,
                                         ss.cfg.opponent_model.empty() ? ss.sim.player1 : ss.cfg.opponent_model}) +
                     synthesis::without_new_defaults(yaml(ss.cfg));  // synthesis.shards: 1 left out
    y.hash = sha256_hex(ss.config_yaml);
    return y;
  }

  // The experiment's filter, then each ablation's own, in that order.
  std::vector<Synthesis> syntheses() {
    std::vector<Synthesis> out{synthesis_item("stage1", s_.synthesis, "", filter_dir_, filter_hash_)};
    for (const auto& a : ablations_)
      if (a.own_filter()) {
        auto& f = ablation_filter_[a.id];
        out.push_back(synthesis_item("stage1-" + a.id, ablation_target(a).synthesis, " (" + a.id + ")", f.first,
                                     f.second));
      }
    return out;
  }

  static bool synthesis_done(const Synthesis& y) {
    return stage_matches(y.ss.out_dir, y.hash) && file_exists(y.ss.out_dir + "/synthesis.json");
  }

  static void synthesize_one(Synthesis y) {
    prepare_stage(y.ss.out_dir, y.hash);
    y.ss.resume = file_exists(y.ss.out_dir + "/state.ckpt");
    std::fprintf(stderr, "experiment: stage 1, synthesizing the safety filter%s%s\n", y.what.c_str(),
                 dist::active() ? (" (rank " + std::to_string(dist::rank()) + ")").c_str() : "");
    synthesis::synthesize(y.ss);
  }

  // Under MPI with a single synthesis to do and synthesis.shards a multiple
  // of the ranks (> 1): every rank synthesizes it together, data-parallel as
  // `mpirun -np K s2c synthesize` does (its rule for equality: the filter of
  // S shards is the same bytes on any K that divides S, so the cache holds
  // for every K). Rank 0 writes the folder and resumes a partial one; the
  // others hold their shards only. false: the syntheses spread as items.
  bool synthesize_together(const std::vector<Synthesis>& items, std::map<size_t, double>& seconds) {
    const int shards = s_.synthesis.shards, K = dist::size();
    if (shards <= 1 || shards % K != 0) return false;
    const std::vector<size_t> left =
        not_done_on_root("stage 1", items.size(), [&](size_t i) { return synthesis_done(items[i]); });
    if (left.size() != 1 || items[left[0]].ss.cfg.shards % K != 0) return false;
    const size_t i = left[0];
    synthesis::SynthesisSetup ss = items[i].ss;
    ss.data_parallel = true;
    ss.resume = true;  // rank 0 resumes from state.ckpt when there is one
    if (root()) {
      prepare_stage(ss.out_dir, items[i].hash);
      std::fprintf(stderr, "experiment: stage 1, synthesizing the safety filter%s on all %d ranks\n",
                   items[i].what.c_str(), K);
    }
    const auto t0 = Clock::now();
    synthesis::synthesize(ss);
    seconds[i] = since(t0);
    return true;
  }

  // Stage 1 (every rank). Under MPI the syntheses that are not cached go
  // round robin to the ranks like the stage-2 runs (a partial folder travels
  // to the rank that resumes it, the finished one back without its resume
  // state, state.ckpt); then every filter folder reaches every rank.
  void stage1() {
    const std::vector<Synthesis> items = syntheses();
    std::map<size_t, double> spread_seconds;  // the items some rank did in this run
    if (dist::active() && synthesize_together(items, spread_seconds)) {
      // every rank took part in the one synthesis (the run level)
    } else if (dist::active()) {
      std::vector<std::string> labels;
      for (const auto& y : items) labels.push_back(y.label());
      std::vector<std::pair<size_t, Item>> todo;
      on_root([&] {
        for (size_t i = 0; i < items.size(); ++i) {
          const Synthesis& y = items[i];
          if (synthesis_done(y)) continue;
          prepare_stage(y.ss.out_dir, y.hash);
          todo.push_back(
              {i, Item{y.label(), folder_input(y.ss.out_dir, file_exists(y.ss.out_dir + "/state.ckpt"))}});
        }
        return std::string();
      });
      spread_folders(
          "stage 1", todo, labels, [&](size_t i) { return items[i].ss.out_dir; },
          [&](size_t i) { synthesize_one(items[i]); },
          [&](size_t i, double seconds, bool) { spread_seconds[i] = seconds; }, {"state.ckpt"});
    }
    if (root())
      for (size_t i = 0; i < items.size(); ++i) {
        const Synthesis& y = items[i];
        auto t0 = Clock::now();
        bool cached = synthesis_done(y);
        double seconds = 0;
        if (auto it = spread_seconds.find(i); it != spread_seconds.end()) {
          cached = false;
          seconds = it->second;
        } else if (!cached) {
          synthesize_one(y);
        }
        *y.filter_dir = y.ss.out_dir + "/filter";
        *y.filter_hash = file_sha(*y.filter_dir + "/networks.ckpt");
        res_.stages.push_back({"stage 1: " + y.label(), seconds + since(t0), cached});
      }
    if (!dist::active()) return;
    // Every filter folder reaches every rank.
    const std::string packs = on_root([&] {
      dist::Writer w;
      for (const auto& y : items) w.str(dist::pack_dir(*y.filter_dir));
      return w.bytes();
    });
    if (root()) return;
    dist::Reader r(packs, "filters from rank 0");
    for (const auto& y : items) {
      *y.filter_dir = y.ss.out_dir + "/filter";
      fs::remove_all(*y.filter_dir);
      dist::unpack_dir(r.str(), *y.filter_dir);
      *y.filter_hash = file_sha(*y.filter_dir + "/networks.ckpt");
    }
  }

  // A full S2C run's settings, and an ablation's (training/experiment/ablations.h).
  AblationTarget ablation_base() const {
    AblationTarget t;
    t.train = s_.train;
    t.train.method = "s2c";
    t.filter = s_.filter;
    t.synthesis = s_.synthesis;
    return t;
  }
  AblationTarget ablation_target(const Ablation& a) const { return apply_ablation(a, ablation_base()); }

  std::string run_dir(const std::string& v, const std::string& m, int seed) const {
    return dir_ + "/stage2/" + v + "/" + m + "/seed" + std::to_string(seed);
  }

  // One stage-2 run: its training setup and the hash of its inputs.
  struct Run {
    std::string variant, method;
    int seed = 0;
    ppo::TrainSetup ts;
    std::string dir, hash, label;
  };

  // `ab`: an ablation of S2C (m is then s2c), in its own folder, with its
  // overrides and, when it has one, its own stage-1 filter.
  Run stage2_run(const std::string& v, const std::string& m, int seed, const Ablation* ab = nullptr) const {
    Run run;
    ppo::TrainSetup& ts = run.ts;
    ts.rules = rules_for(v);
    ts.sim = s_.sim;
    ts.train = s_.train;
    ts.filter = s_.filter;
    std::string fdir = filter_dir_, fhash = filter_hash_;
    if (ab) {
      const AblationTarget t = ablation_target(*ab);
      ts.train = t.train;
      ts.filter = t.filter;
      if (ab->own_filter()) std::tie(fdir, fhash) = ablation_filter_.at(ab->id);
    }
    const std::string name = ab ? ab->id : m;
    ts.train.method = m;
    ts.train.seed = seed;
    // Only this method's own settings enter its hash.
    ppo::TrainConfig hashed = ts.train;
    hashed.filter.clear();
    safe::MethodsConfig defaults;
    if (m != "nom") hashed.methods.nom = defaults.nom;
    if (m != "lag") hashed.methods.lag = defaults.lag;
    if (m != "cpo") hashed.methods.cpo = defaults.cpo;
    std::string inputs = "stage 2\n" + model_assets_hash() + yaml(ts.rules) +
                         sim_inputs(ts.sim, {ts.sim.player0, ts.sim.player1}) + train_yaml(hashed);
    if (safe::trains_behind_filter(m)) {
      inputs += "filter " + fhash + "\n" + yaml(ts.filter);
      ts.train.filter = fdir;
    }
    run.variant = v;
    run.method = name;
    run.seed = seed;
    run.dir = run_dir(v, name, seed);
    run.hash = sha256_hex(inputs);
    run.label = v + " " + name + " seed " + std::to_string(seed);
    ts.out_dir = run.dir;
    ts.config_yaml = inputs;
    return run;
  }

  // The stage-2 runs of game `v`: every (method, seed), then every (ablation, seed).
  std::vector<Run> variant_runs(const std::string& v) const {
    std::vector<Run> out;
    for (const auto& m : e_.methods)
      for (int seed : e_.seeds) out.push_back(stage2_run(v, m, seed));
    for (const auto& a : ablations_)
      for (int seed : e_.seeds) out.push_back(stage2_run(v, "s2c", seed, &a));
    return out;
  }

  std::vector<Run> stage2_runs() const {
    std::vector<Run> out;
    for (const auto& v : e_.variants)
      for (auto& r : variant_runs(v)) out.push_back(std::move(r));
    return out;
  }

  static bool run_done(const Run& r) { return stage_matches(r.dir, r.hash) && file_exists(r.dir + "/train.json"); }

  static void train_run(Run r) {
    prepare_stage(r.dir, r.hash);
    r.ts.resume = file_exists(r.dir + "/state.ckpt");
    std::fprintf(stderr, "experiment: stage 2, %s game, %s seed %d%s\n", r.variant.c_str(), r.method.c_str(), r.seed,
                 dist::active() ? (" (rank " + std::to_string(dist::rank()) + ")").c_str() : "");
    ppo::train(r.ts);
  }

  // Runs job(k) for k in [0, n): experiment.jobs at a time in one process,
  // one at a time under mpirun (each rank's items are spread already). The
  // jobs' progress lines are plain while several report at once.
  void in_jobs(int n, const std::function<void(int)>& job) const {
    const int at_once = dist::active() ? 1 : std::min(e_.jobs, n);
    Progress::set_plain(at_once > 1);
    try {
      run_each(n, at_once, job);
    } catch (...) {
      Progress::set_plain(false);
      throw;
    }
    Progress::set_plain(false);
  }

  void stage2(const std::string& v) {
    const std::vector<Run> runs = variant_runs(v);
    std::vector<double> seconds(runs.size(), 0);
    std::vector<char> cached(runs.size(), 0);
    std::vector<size_t> todo;
    for (size_t i = 0; i < runs.size(); ++i) {
      if (auto it = spread_seconds_.find(runs[i].dir); it != spread_seconds_.end())
        seconds[i] = it->second;  // done by some rank in this run
      else if (run_done(runs[i]))
        cached[i] = 1;
      else
        todo.push_back(i);
    }
    in_jobs(int(todo.size()), [&](int k) {
      const auto t0 = Clock::now();
      train_run(runs[todo[size_t(k)]]);
      seconds[todo[size_t(k)]] = since(t0);
    });
    for (size_t i = 0; i < runs.size(); ++i)
      res_.stages.push_back({"stage 2: " + runs[i].label, seconds[i], cached[i] != 0});
  }

  // Under MPI with train.ppo.shards a multiple of the ranks (> 1): every
  // stage-2 run that is not cached is trained by all the ranks together, one
  // run after another, data-parallel as `mpirun -np K s2c train` (its rule
  // for equality: a run of S shards is the same bytes on any K that divides
  // S, so the cache holds for every K). Rank 0 writes the run folders and
  // resumes a partial one; the others hold their shards only. false: the
  // runs spread as items, one per rank.
  bool train_together(const std::vector<Run>& runs) {
    const int shards = s_.train.ppo.shards, K = dist::size();
    if (shards <= 1 || shards % K != 0) return false;
    for (size_t i : not_done_on_root("stage 2", runs.size(), [&](size_t k) { return run_done(runs[k]); })) {
      Run r = runs[i];
      r.ts.data_parallel = true;
      if (root()) {
        prepare_stage(r.dir, r.hash);
        r.ts.resume = file_exists(r.dir + "/state.ckpt");
        std::fprintf(stderr, "experiment: stage 2, %s game, %s seed %d on all %d ranks\n", r.variant.c_str(),
                     r.method.c_str(), r.seed, K);
      }
      const auto t0 = Clock::now();
      ppo::train(r.ts);
      if (root()) spread_seconds_[r.dir] = since(t0);
    }
    return true;
  }

  // Every stage-2 run of every game that is not cached, spread over the ranks
  // (or trained by all of them together: train_together). A run's folder
  // travels as a pack: a partial one (state.ckpt) from rank 0 to the rank
  // that resumes it, the finished one back to rank 0.
  void spread_stage2() {
    const std::vector<Run> runs = stage2_runs();
    if (train_together(runs)) return;
    std::vector<std::string> labels;
    for (const auto& r : runs) labels.push_back(r.label);
    std::vector<std::pair<size_t, Item>> todo;
    if (root())
      for (size_t i = 0; i < runs.size(); ++i) {
        const Run& r = runs[i];
        if (run_done(r)) continue;
        const bool partial = stage_matches(r.dir, r.hash) && file_exists(r.dir + "/state.ckpt");
        todo.push_back({i, Item{r.label, folder_input(r.dir, partial)}});
      }
    spread_folders(
        "stage 2", todo, labels, [&](size_t i) { return runs[i].dir; }, [&](size_t i) { train_run(runs[i]); },
        [&](size_t i, double seconds, bool) { spread_seconds_[runs[i].dir] = seconds; });
  }

  // Rank 0: a folder that came as a pack replaces `dir` at once.
  static void store_dir(const std::string& pack, const std::string& dir) {
    const std::string part = dir + ".part";
    fs::remove_all(part);
    dist::unpack_dir(pack, part);
    make_dirs(fs::path(dir).parent_path().string());
    replace_dir_atomic(part, dir);
  }

  // The pool of game `v` in its fixed order (every method, then every
  // filtered variant, each per seed): names, filters and checkpoint paths
  // only, so that every rank can list it without the checkpoints.
  std::vector<Entry> pool_members(const std::string& v) const {
    std::vector<Entry> out;
    auto add = [&](const std::string& method, int seed, bool filtered, const std::string& name) {
      Entry e;
      e.id = {name, seed};
      e.filtered = filtered;
      e.checkpoint = run_dir(v, method, seed) + "/selected.ckpt";
      out.push_back(std::move(e));
    };
    for (const auto& m : e_.methods)
      for (int seed : e_.seeds) add(m, seed, safe::trains_behind_filter(m), m);
    for (const auto& m : e_.filtered)
      for (int seed : e_.seeds) add(m, seed, true, m + "+f");
    return out;
  }

  // The pool with its networks loaded.
  std::vector<Entry> pool(const std::string& v) const {
    std::vector<Entry> out = pool_members(v);
    for (Entry& e : out) {
      auto ck = nn::Checkpoint::load(e.checkpoint);
      for (int p = 0; p < 2; ++p)
        e.seat[size_t(p)] = std::make_shared<policy::TaskPolicy>(
            policy::TaskPolicy::load(ck, "seat" + std::to_string(p)));
    }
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
    if (e.filtered) p.filter = e.own_filter ? e.own_filter : the_filter();
    return p;
  }

  static eval::Side side(int seat_winner, int row_seat) {
    if (seat_winner < 0) return eval::Side::none;
    return seat_winner == row_seat ? eval::Side::row : eval::Side::col;
  }

  // A tournament's players, the key of each (name and checkpoint hash) and
  // whether its games are all cached.
  struct TournamentPlan {
    std::string dir;
    std::vector<Entry> players;
    std::vector<std::string> player_key;
    std::string hash, settings_hash;
    bool complete = false;
    // Row player i sits in `seat` against j: the (pair, seat) cells in order.
    struct Cell {
      int i = 0, j = 0, seat = 0;
      std::string job;  // DIR/jobs/HASH.csv
    };
    std::vector<Cell> cells;
  };

  // The simulation the tournament plays in: sim.randomization's spawn ranges
  // widened by experiment.start_jitter (with randomization off, only the
  // spawn is jittered: unit physics scales, no latency). 0: s_.sim itself.
  sim::SimConfig tournament_sim() const {
    sim::SimConfig sc = s_.sim;
    if (e_.start_jitter <= 0) return sc;
    auto& rz = sc.randomization;
    if (!rz.enabled) {
      rz.enabled = true;
      rz.friction = rz.mass = rz.kp = rz.kd = {1.0, 1.0};
      rz.max_latency_substeps = 0;
      rz.spawn_xy = rz.spawn_yaw = 0;
    }
    rz.spawn_xy += e_.start_jitter;
    rz.spawn_yaw += e_.start_jitter;
    return sc;
  }

  // A player's key in a tournament's (pair, seat) jobs: its name, checkpoint and filter.
  static std::string player_key(const Entry& p) {
    return eval::player_label(p.id) + (p.filtered ? " filtered " : " ") + file_sha(p.checkpoint) + p.key_extra;
  }

  // The settings of the tournament's games (the ablation stage plays under the same).
  std::string tournament_settings(const std::string& v) const {
    return "tournament\n" + model_assets_hash() + yaml(rules_for(v)) +
           sim_inputs(s_.sim, {s_.sim.player0, s_.sim.player1}) + yaml(s_.filter) + "filter " + filter_hash_ +
           "\ngames " + std::to_string(e_.games_per_cell) + " seed " + std::to_string(e_.tournament_seed) + "\n" +
           // Only when not the defaults, so that earlier tournaments stay cached.
           (e_.tournament_actions != "mean" || e_.start_jitter > 0
                ? "actions " + e_.tournament_actions + " jitter " + yaml(tournament_sim().randomization) + "\n"
                : std::string());
  }

  // Row player i sits in `seat` against j: a cell's job file, by the two players' keys.
  static std::string job_file(const TournamentPlan& tp, int i, int j, int seat) {
    return tp.dir + "/jobs/" +
           sha256_hex(tp.player_key[size_t(i)] + "\n" + tp.player_key[size_t(j)] + "\nseat " + std::to_string(seat))
               .substr(0, 20) +
           ".csv";
  }

  TournamentPlan plan_tournament(const std::string& v) const {
    TournamentPlan tp;
    tp.dir = dir_ + "/tournament/" + v;
    tp.players = pool(v);
    // The folder is keyed by the settings; each (pair, seat) job by the two
    // players' checkpoints too, so retraining one method redoes only its games.
    const std::string settings = tournament_settings(v);
    std::string inputs = settings;
    for (const auto& p : tp.players) {
      tp.player_key.push_back(player_key(p));
      inputs += tp.player_key.back() + "\n";
    }
    tp.hash = sha256_hex(inputs);
    tp.settings_hash = sha256_hex(settings);
    tp.complete = stage_matches(tp.dir, tp.settings_hash) && file_exists(tp.dir + "/games.csv") &&
                  file_exists(tp.dir + "/pool.sha") && read_file(tp.dir + "/pool.sha") == tp.hash;
    const int P = int(tp.players.size());
    for (int i = 0; i < P; ++i)
      for (int j = i + 1; j < P; ++j)
        for (int seat = 0; seat < 2; ++seat) tp.cells.push_back({i, j, seat, job_file(tp, i, j, seat)});
    return tp;
  }

  // The games of one (pair, seat) cell.
  std::vector<eval::GameRecord> play_cell(const TournamentPlan& tp, const TournamentPlan::Cell& c,
                                          const std::shared_ptr<const sim::World>& world, ThreadPool& pool) {
    const Entry& a = tp.players[size_t(c.i)];
    const Entry& b = tp.players[size_t(c.j)];
    const int seat = c.seat;
    arena::MatchOptions mo;
    mo.games = e_.games_per_cell;
    mo.seed = uint64_t(e_.tournament_seed);
    mo.parallel = e_.parallel_games;
    // experiment.tournament_actions: sampled actions come from arena's stream per game and seat.
    auto who = [&](const Entry& x, int s) {
      arena::Player p = player(x, s);
      p.deterministic = e_.tournament_actions != "sampled";
      return p;
    };
    auto r = seat == 0 ? arena::play(world, who(a, 0), who(b, 1), mo, &pool)
                       : arena::play(world, who(b, 0), who(a, 1), mo, &pool);
    std::vector<eval::GameRecord> games;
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
    return games;
  }

  // The cells without a job file, spread over the ranks; each result is the
  // job's CSV. Rank 0 has the plan; the others get the pool's checkpoints.
  void spread_cells(const std::string& v, TournamentPlan& tp, const std::shared_ptr<const sim::World>& world,
                    ThreadPool& pool) {
    std::vector<std::string> labels;
    for (const auto& c : tp.cells)
      labels.push_back(v + " " + eval::player_label(tp.players[size_t(c.i)].id) + " vs " +
                       eval::player_label(tp.players[size_t(c.j)].id) + " seat " + std::to_string(c.seat));
    std::vector<std::pair<size_t, Item>> todo;
    if (root())
      for (size_t k = 0; k < tp.cells.size(); ++k)
        if (!file_exists(tp.cells[k].job)) todo.push_back({k, Item{labels[k], {}}});
    spread(
        "tournament", todo, labels,
        [&](size_t k, const std::string&) {
          const auto& c = tp.cells[k];
          auto games = play_cell(tp, c, world, pool);
          eval::write_games(c.job, games);
          if (root()) return std::string();
          std::string csv = read_file(c.job);
          fs::remove(c.job);
          return csv;
        },
        [&](size_t k, const std::string& csv, double) {
          if (!csv.empty()) write_file_atomic(tp.cells[k].job, csv);
        });
  }

  // A rank other than 0 in the tournament of game `v`.
  void tournament_worker(const std::string& v) {
    std::string msg = on_root([] { return std::string(); });
    if (msg.empty() || msg[0] != 'P') return;  // cached on rank 0
    dist::unpack_dir(std::string_view(msg).substr(1), dir_);
    TournamentPlan tp = plan_tournament(v);
    make_dirs(tp.dir + "/jobs");
    auto world = sim::World::build(tournament_sim(), rules_for(v));
    ThreadPool pool(s_.train.ppo.threads);
    spread_cells(v, tp, world, pool);
  }

  eval::GameResults tournament(const std::string& v) {
    auto t0 = Clock::now();
    TournamentPlan tp;
    // Rank 0 plans; under MPI the pool's checkpoints reach the other ranks.
    on_root([&] {
      tp = plan_tournament(v);
      if (!tp.complete) {
        prepare_stage(tp.dir, tp.settings_hash);
        make_dirs(tp.dir + "/jobs");
      }
      if (!dist::active()) return std::string();
      if (tp.complete) return std::string("C");
      std::vector<std::string> ckpts;
      for (const auto& p : tp.players) ckpts.push_back(fs::relative(p.checkpoint, dir_).generic_string());
      std::sort(ckpts.begin(), ckpts.end());
      ckpts.erase(std::unique(ckpts.begin(), ckpts.end()), ckpts.end());
      return "P" + dist::pack_files(dir_, ckpts);
    });
    const std::string& dir = tp.dir;
    std::vector<eval::GameRecord> all;
    if (tp.complete) {
      all = eval::read_games(dir + "/games.csv");
    } else {
      auto world = sim::World::build(tournament_sim(), rules_for(v));
      ThreadPool pool(s_.train.ppo.threads);
      if (dist::active()) spread_cells(v, tp, world, pool);  // every job file is there after this
      const long jobs = long(tp.cells.size());
      Progress prog("tournament " + v, jobs, "jobs");
      long done = 0;
      std::vector<std::string> used;
      for (const auto& c : tp.cells) {
        used.push_back(c.job);
        std::vector<eval::GameRecord> games;
        if (file_exists(c.job)) {
          games = eval::read_games(c.job);
        } else {
          games = play_cell(tp, c, world, pool);
          eval::write_games(c.job, games);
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
      write_file_atomic(dir + "/pool.sha", tp.hash);
    }
    res_.stages.push_back({"tournament: " + v, since(t0), tp.complete});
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

  // An ablation's player for seed `seed`: its selected checkpoint behind its
  // own filter (its filter settings, and its own stage-1 networks when it has them).
  Entry ablation_entry(const std::string& v, const Ablation& a, int seed) {
    Entry e;
    e.id = {a.id, seed};
    e.filtered = true;
    e.checkpoint = run_dir(v, a.id, seed) + "/selected.ckpt";
    auto ck = nn::Checkpoint::load(e.checkpoint);
    for (int p = 0; p < 2; ++p)
      e.seat[size_t(p)] =
          std::make_shared<policy::TaskPolicy>(policy::TaskPolicy::load(ck, "seat" + std::to_string(p)));
    const AblationTarget t = ablation_target(a);
    std::string fdir = filter_dir_, fhash = filter_hash_;
    if (a.own_filter()) std::tie(fdir, fhash) = ablation_filter_.at(a.id);
    filter::FilterMeta want;
    want.robot = s_.sim.player0;
    e.own_filter = filter::load_filter(fdir, t.filter, want);
    e.key_extra = " filter " + fhash + " " + sha256_hex(yaml(t.filter));
    return e;
  }

  // The ablation stage (DIR/ablations/GAME, rank 0): every (ablation, seed)
  // plays every member of the main pool, both seats, under the tournament's
  // settings; a (pair, seat) job per file, keyed like the tournament's, so a
  // rerun plays only what is missing. Then the report's "Ablations" section.
  void ablation_stage(const std::string& v, const std::vector<eval::GameRecord>& main_games) {
    auto t0 = Clock::now();
    TournamentPlan tp;
    tp.dir = dir_ + "/ablations/" + v;
    tp.players = pool(v);
    const int P = int(tp.players.size());
    for (const auto& a : ablations_)
      for (int seed : e_.seeds) tp.players.push_back(ablation_entry(v, a, seed));
    for (const auto& p : tp.players) tp.player_key.push_back(player_key(p));
    for (int i = P; i < int(tp.players.size()); ++i)
      for (int j = 0; j < P; ++j)
        for (int seat = 0; seat < 2; ++seat) tp.cells.push_back({i, j, seat, job_file(tp, i, j, seat)});
    prepare_stage(tp.dir, sha256_hex("ablations\n" + tournament_settings(v)));
    make_dirs(tp.dir + "/jobs");
    bool cached = true;
    std::vector<eval::GameRecord> games;
    std::shared_ptr<const sim::World> world;
    ThreadPool pool(s_.train.ppo.threads);
    Progress prog("ablations " + v, long(tp.cells.size()), "jobs");
    long done = 0;
    std::vector<std::string> used;
    for (const auto& c : tp.cells) {
      used.push_back(c.job);
      std::vector<eval::GameRecord> g;
      if (file_exists(c.job)) {
        g = eval::read_games(c.job);
      } else {
        if (!world) world = sim::World::build(tournament_sim(), rules_for(v));
        g = play_cell(tp, c, world, pool);
        eval::write_games(c.job, g);
        cached = false;
      }
      games.insert(games.end(), g.begin(), g.end());
      prog.update(++done);
    }
    prog.finish();
    for (const auto& f : fs::directory_iterator(tp.dir + "/jobs"))
      if (std::find(used.begin(), used.end(), f.path().string()) == used.end()) fs::remove(f.path());
    eval::write_games(tp.dir + "/games.csv", games);
    res_.stages.push_back({"ablations: " + v, since(t0), cached});
    eval::BootstrapOptions bo;
    bo.replicates = e_.bootstrap;
    bo.seed = uint64_t(e_.tournament_seed);
    bo.threads = s_.train.ppo.threads;
    const AblationTables t = ablation_tables(v, ablations_, main_games, games, eval::EloOptions{}, bo);
    ablation_sections_.push_back({"Ablations: " + v + " game", t.markdown});
    transfer_files_.push_back({"ablations_" + v + ".csv", t.csv,
                               "the ablations of the " + v + " game against full S2C, one row per (variant, seed) "
                               "and one per variant (seed 'all'; rates as fractions); their games are in "
                               "ablations/" + v + "/games.csv"});
  }

  // Games of every pool member, each seat, against scripted opponents
  // (training/eval/transfer.h), in DIR/NAME/GAME: on each of `bodies` (the
  // member's robot model swapped; the opponent stays on its own) against
  // each of `opponents` ("default": the other seat's default strategy),
  // `games` a cell from the tournament's start seeds. Cached by its inputs.
  // Rank 0 plays it all (it is small).
  std::vector<eval::TransferGame> scripted_games(const std::string& name, const std::string& v,
                                                 const std::vector<std::string>& bodies,
                                                 const std::vector<std::string>& opponents, int games_per_cell) {
    auto t0 = Clock::now();
    const std::string dir = dir_ + "/" + name + "/" + v;
    const game::Rules rules = rules_for(v);
    std::vector<Entry> players = pool(v);
    std::vector<std::string> models{s_.sim.player0, s_.sim.player1};
    models.insert(models.end(), bodies.begin(), bodies.end());
    std::string inputs = name + "\n" + model_assets_hash() + yaml(rules) + sim_inputs(s_.sim, models) +
                         yaml(s_.filter) + "filter " + filter_hash_ + "\ngames " + std::to_string(games_per_cell) +
                         " seed " + std::to_string(e_.tournament_seed) + "\n";
    for (const auto& b : bodies) inputs += "body " + b + "\n";
    if (opponents != std::vector<std::string>{"default"})  // (the transfer stage's hash predates the list)
      for (const auto& o : opponents) inputs += "opponent " + o + "\n";
    if (!s_.sim.robots.go2walk.policy.empty())
      inputs += "walker " + file_sha(asset_path(s_.sim.robots.go2walk.policy)) + "\n";
    for (const auto& p : players)
      inputs += eval::player_label(p.id) + (p.filtered ? " filtered " : " ") + file_sha(p.checkpoint) + "\n";
    const std::string hash = sha256_hex(inputs);
    std::vector<eval::TransferGame> games;
    const bool cached = stage_matches(dir, hash) && file_exists(dir + "/games.csv");
    if (cached) {
      games = eval::parse_transfer(read_file(dir + "/games.csv"), dir + "/games.csv");
    } else {
      prepare_stage(dir, hash);
      ThreadPool tp(s_.train.ppo.threads);
      Progress prog(name + " " + v, long(bodies.size() * opponents.size() * 2 * players.size()), "cells");
      long done = 0;
      for (const auto& body : bodies)
        for (int seat = 0; seat < 2; ++seat) {
          sim::SimConfig sc = s_.sim;
          (seat == 0 ? sc.player0 : sc.player1) = body;
          auto world = sim::World::build(sc, rules);
          for (const auto& o : opponents) {
            arena::Player opp;
            opp.scripted = o == "default" ? sim::default_strategy(rules, 1 - seat) : o;
            opp.label = opp.scripted;
            arena::MatchOptions mo;
            mo.games = games_per_cell;
            mo.seed = uint64_t(e_.tournament_seed);
            mo.parallel = e_.parallel_games;
            for (const auto& p : players) {
              auto r = seat == 0 ? arena::play(world, player(p, 0), opp, mo, &tp)
                                 : arena::play(world, opp, player(p, 1), mo, &tp);
              for (const auto& g : r) {
                const auto& sm = g.summary;
                eval::TransferGame t;
                t.method = p.id.method;
                t.seed = p.id.seed;
                t.seat = seat;
                t.body = body;
                t.opponent = opp.scripted;
                t.game = g.game;
                t.start_seed = g.start_seed;
                t.winner = sm.verdict.winner < 0 ? 0 : sm.verdict.winner == seat ? 1 : -1;
                t.cause = game::cause_name(sm.verdict.cause);
                t.ego_violation = sm.violated[size_t(seat)];
                t.interventions = sm.interventions[size_t(seat)];
                t.steps = sm.steps;
                games.push_back(std::move(t));
              }
              prog.update(++done);
            }
          }
        }
      prog.finish();
      write_file_atomic(dir + "/games.csv", eval::transfer_csv(games));
    }
    res_.stages.push_back({name + ": " + v, since(t0), cached});
    return games;
  }

  // Transfer: the training body and each body of experiment.transfer, against
  // the other seat's default strategy.
  void transfer(const std::string& v) {
    std::vector<std::string> bodies{s_.sim.player0};
    bodies.insert(bodies.end(), e_.transfer.begin(), e_.transfer.end());
    auto games = scripted_games("transfer", v, bodies, {"default"}, e_.transfer_games);
    auto rows = eval::transfer_table(games, s_.sim.player0);
    std::string body_list;
    for (const auto& b : e_.transfer) body_list += (body_list.empty() ? "" : ", ") + b;
    transfer_sections_.push_back({"Transfer: " + v + " game, " + s_.sim.player0 + " → " + body_list,
                                  eval::transfer_markdown(rows, s_.sim.player0, e_.transfer_games)});
    transfer_files_.push_back({"transfer_" + v + ".csv", eval::transfer_table_csv(rows),
                               "the transfer table of the " + v + " game (rates as fractions); its games are in "
                               "transfer/" + v + "/games.csv"});
  }

  // Unseen opponents (the paper's hardware claim, in simulation): every pool
  // member against each scripted strategy of experiment.unseen on its
  // training body, outside the Elo pool.
  void unseen(const std::string& v) {
    auto games = scripted_games("unseen", v, {s_.sim.player0}, e_.unseen, e_.unseen_games);
    auto rows = eval::unseen_table(games);
    transfer_sections_.push_back({"Unseen opponents: " + v + " game",
                                  eval::unseen_markdown(rows, e_.unseen_games)});
    transfer_files_.push_back({"unseen_" + v + ".csv", eval::unseen_table_csv(rows),
                               "the unseen-opponent table of the " + v + " game (rates as fractions); its games "
                               "are in unseen/" + v + "/games.csv"});
  }

  // A trained best response (training/exploit) against one pool member, both
  // seats, behind the member's filter when it is deployed with one: a stage
  // of its own (DIR/exploit/GAME/NAME/seedK, keyed by its inputs: resumed
  // when interrupted). Needs the member's checkpoint (its hash is an input).
  struct BestResponse {
    exploit::ExploitSetup es;
    std::string hash;
  };

  static std::string best_response_label(const std::string& v, const Entry& p) {
    return v + " best response to " + eval::player_label(p.id);
  }

  std::string best_response_dir(const std::string& v, const Entry& p) const {
    return dir_ + "/exploit/" + v + "/" + p.id.method + "/seed" + std::to_string(p.id.seed);
  }

  BestResponse best_response(const std::string& v, const Entry& p) const {
    BestResponse b;
    exploit::ExploitSetup& es = b.es;
    es.rules = rules_for(v);
    es.sim = s_.sim;
    es.train = s_.train;
    es.train.method = e_.exploit_method;
    es.train.seed = p.id.seed;
    es.train.filter.clear();
    es.filter = s_.filter;
    es.against = p.checkpoint;
    es.against_filter = p.filtered ? filter_dir_ : std::string();
    es.budget = e_.exploit_budget;
    es.games = e_.exploit_games;
    es.eval_seed = derive_seed(uint64_t(e_.tournament_seed), 1313);
    es.parallel = e_.parallel_games;
    std::string inputs = "exploit\n" + model_assets_hash() + yaml(es.rules) +
                         sim_inputs(s_.sim, {s_.sim.player0, s_.sim.player1}) + train_yaml(es.train) + "against " +
                         file_sha(p.checkpoint) + "\nbudget " + std::to_string(es.budget) + " games " +
                         std::to_string(es.games) + " seed " + std::to_string(es.eval_seed) + "\n";
    if (p.filtered || safe::trains_behind_filter(e_.exploit_method)) inputs += "filter " + filter_hash_ + "\n" + yaml(s_.filter);
    if (p.filtered) inputs += "frozen behind the filter\n";
    if (safe::trains_behind_filter(e_.exploit_method)) es.train.filter = filter_dir_;
    es.out_dir = best_response_dir(v, p);
    es.config_yaml = inputs;
    es.resume = true;
    b.hash = sha256_hex(inputs);
    return b;
  }

  static bool best_response_done(const BestResponse& b, exploit::ExploitResult* r = nullptr) {
    exploit::ExploitResult tmp;
    return stage_matches(b.es.out_dir, b.hash) && exploit::read_result(b.es.out_dir, r ? *r : tmp);
  }

  static exploit::ExploitResult train_best_response(const std::string& v, const Entry& p, const BestResponse& b) {
    prepare_stage(b.es.out_dir, b.hash);
    std::fprintf(stderr, "experiment: best response, %s game, against %s%s\n", v.c_str(),
                 eval::player_label(p.id).c_str(),
                 dist::active() ? (" (rank " + std::to_string(dist::rank()) + ")").c_str() : "");
    return exploit::run_exploit(b.es);
  }

  // Under MPI (every rank): the best responses that are not cached, spread
  // over the ranks like the stage-2 runs. An item's input is the member's
  // checkpoint and what rank 0 has of the item's folder (a partial one
  // resumes); its result is the finished folder. Returns (rank 0) whether
  // any ran.
  bool spread_best_responses(const std::string& v) {
    const std::vector<Entry> members = pool_members(v);
    std::vector<std::string> labels;
    for (const auto& p : members) labels.push_back(best_response_label(v, p));
    std::vector<std::pair<size_t, Item>> todo;
    on_root([&] {
      for (size_t i = 0; i < members.size(); ++i) {
        const BestResponse b = best_response(v, members[i]);
        if (best_response_done(b)) continue;
        prepare_stage(b.es.out_dir, b.hash);
        const std::string ckpt = fs::relative(members[i].checkpoint, dir_).generic_string();
        todo.push_back({i, Item{labels[i], folder_input(b.es.out_dir, true, {ckpt})}});
      }
      return std::string();
    });
    spread_folders(
        "best responses", todo, labels, [&](size_t i) { return best_response_dir(v, members[i]); },
        [&](size_t i) { train_best_response(v, members[i], best_response(v, members[i])); },
        [&](size_t i, double, bool from_other_rank) {
          if (!from_other_rank) return;
          const Entry& p = members[i];
          const std::string dir = best_response_dir(v, p);
          // exploit.json names the frozen policy's files: rank 0's, not the rank's scratch copies.
          auto j = nlohmann::json::parse(read_file(dir + "/exploit.json"));
          j["against"] = p.checkpoint;
          j["filter"] = p.filtered ? filter_dir_ : std::string();
          write_file_atomic(dir + "/exploit.json", j.dump(2) + "\n");
        });
    return !todo.empty();
  }

  // The best responses of game `v`, into its results (the report's section
  // "Exploitability by a trained best response"). Under MPI they are spread
  // first; one process (or what remains) runs them here.
  void best_responses(const std::string& v, eval::GameResults* into = nullptr) {
    auto t0 = Clock::now();
    bool all_cached = true;
    if (dist::active() && spread_best_responses(v)) all_cached = false;
    if (!root()) return;
    const std::vector<Entry> members = pool_members(v);
    std::vector<BestResponse> items;  // each hashes its member's checkpoint: once
    std::vector<exploit::ExploitResult> results(members.size());
    std::vector<size_t> todo;
    for (size_t i = 0; i < members.size(); ++i) {
      items.push_back(best_response(v, members[i]));
      if (!best_response_done(items[i], &results[i])) todo.push_back(i);
    }
    if (!todo.empty()) all_cached = false;
    in_jobs(int(todo.size()), [&](int k) {
      const size_t i = todo[size_t(k)];
      results[i] = train_best_response(v, members[i], items[i]);
    });
    if (into)
      for (size_t i = 0; i < members.size(); ++i)
        into->responses.push_back(exploit::trained_response(results[i], members[i].id));
    res_.stages.push_back({"best responses: " + v, since(t0), all_cached});
    if (into)
      into->responses_about = "A fresh " + safe::display_name(e_.exploit_method) + " policy trained for " +
                              std::to_string(e_.exploit_budget) +
                              " iterations per seat against each pool member held fixed (behind its filter when it "
                              "is deployed with one), then " + std::to_string(e_.exploit_games) +
                              " games per seat from fixed start states.";
  }

  void deploy(const std::string& v) {
    const std::string dir = dir_ + "/deploy/" + v, tmp = dir + ".tmp";
    fs::remove_all(tmp);
    make_dirs(tmp + "/policies");
    make_dirs(tmp + "/filter");
    policy::DeployManifest man;
    man.robot = s_.sim.player0;
    man.opponent = s_.sim.player1;
    man.variant = v;
    const int seed = e_.seeds.front();
    auto add = [&](const std::string& method, const std::string& name, bool filtered) {
      const std::string rel = "policies/" + name + ".ckpt";
      write_file_atomic(tmp + "/" + rel, read_file(run_dir(v, method, seed) + "/selected.ckpt"));
      man.methods.push_back({name, rel, filtered});
    };
    for (const auto& m : e_.methods) add(m, m, safe::trains_behind_filter(m));
    for (const auto& m : e_.filtered) add(m, m + "+f", true);
    if (uses_filter_)
      for (const char* f : {"networks.ckpt", "filter.yaml"})
        write_file_atomic(tmp + "/filter/" + f, read_file(filter_dir_ + "/" + f));
    policy::write_manifest(tmp, man);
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
       << e_.tournament_seed << ", " << e_.tournament_actions << " actions, start jitter " << e_.start_jitter
       << " |\n";
    if (!ablations_.empty()) {
      std::string list;
      for (const auto& a : ablations_) list += (list.empty() ? "" : ", ") + a.display + " (" + a.entry + ")";
      st << "| ablations | " << list << " |\n";
    }
    st << "\n";
    st << "Time per stage (this run; cached stages took no time):\n\n| stage | seconds | cached |\n|---|---|---|\n";
    for (auto& s : res_.stages) st << "| " << s.stage << " | " << Progress::num(s.seconds) << " | " << (s.cached ? "yes" : "") << " |\n";
    in.setup = st.str();
    in.results = results;
    for (const auto& sec : transfer_sections_) in.sections.push_back({sec.first, sec.second});
    for (const auto& sec : ablation_sections_) in.sections.push_back({sec.first, sec.second});
    in.files = transfer_files_;
    eval::ReportOptions ro = report_options();
    if (dist::active()) {
      // The other ranks evaluate the same games with us (report_worker) and
      // take their share of every bootstrap's replicates.
      std::string inputs = report_inputs(results);
      root_broadcast(inputs);
      std::fprintf(stderr, "experiment: report, the bootstrap replicates shared over %d ranks\n", dist::size());
    }
    eval::write_report(in, ro, dir_ + "/report");
    res_.report_dir = dir_ + "/report";
    res_.stages.push_back({"report", since(t0), false});
  }

  eval::ReportOptions report_options() const {
    eval::ReportOptions ro;
    ro.bootstrap.replicates = e_.bootstrap;
    ro.bootstrap.seed = uint64_t(e_.tournament_seed);
    ro.bootstrap.threads = s_.train.ppo.threads;
    ro.figures = e_.figures;
    if (dist::active()) ro.bootstrap.runner = rank_runner(s_.train.ppo.threads);
    return ro;
  }

  // A bootstrap's replicates shared over the ranks (dist::share: rank k
  // computes its part of them on its threads, every rank gets them all in
  // replicate order). Each replicate is a pure function of its index and the
  // data, so the numbers are one process's.
  static eval::ReplicateRunner rank_runner(int threads) {
    return [threads](int R, const eval::ReplicateFn& one) { return dist::share(R, threads, one); };
  }

  // What the other ranks need to evaluate the games as rank 0 does: per game
  // its name, source, games and trained best responses (not the training
  // curves, which no bootstrap reads).
  static std::string report_inputs(const std::vector<eval::GameResults>& results) {
    dist::Writer w;
    w.u64(results.size());
    for (const auto& r : results) {
      w.str(r.game).str(r.source).str(eval::games_csv(r.games)).u64(r.responses.size());
      for (const auto& t : r.responses) {
        w.str(t.player.method).i64(t.player.seed);
        for (const eval::Outcomes* o : {&t.trained, &t.untrained}) w.i64(o->wins).i64(o->draws).i64(o->losses);
        for (double x : {t.ci.lo, t.ci.hi, t.untrained_ci.lo, t.untrained_ci.hi, t.gain, t.gain_ci.lo, t.gain_ci.hi})
          w.f64(x);
      }
    }
    return w.bytes();
  }

  static std::vector<eval::GameResults> parse_report_inputs(const std::string& bytes) {
    dist::Reader r(bytes, "report inputs from rank 0");
    std::vector<eval::GameResults> out(size_t(r.u64()));
    for (auto& g : out) {
      g.game = r.str();
      g.source = r.str();
      g.games = eval::parse_games(r.str(), "games of " + g.game + " from rank 0");
      g.responses.resize(size_t(r.u64()));
      for (auto& t : g.responses) {
        t.player.method = r.str();
        t.player.seed = int(r.i64());
        for (eval::Outcomes* o : {&t.trained, &t.untrained}) {
          o->wins = r.i64();
          o->draws = r.i64();
          o->losses = r.i64();
        }
        for (double* x : {&t.ci.lo, &t.ci.hi, &t.untrained_ci.lo, &t.untrained_ci.hi, &t.gain, &t.gain_ci.lo,
                          &t.gain_ci.hi})
          *x = r.f64();
      }
    }
    return out;
  }

  // A rank other than 0: its share of the report's bootstraps (report()).
  void report_worker() {
    if (!dist::active()) return;
    std::string inputs;
    root_broadcast(inputs);
    const eval::ReportOptions ro = report_options();
    for (const auto& g : parse_report_inputs(inputs)) eval::evaluate(g, ro);
  }

  const ExperimentSetup& s_;
  const ExperimentConfig& e_;
  std::string dir_;
  bool uses_filter_ = false;
  std::string filter_dir_, filter_hash_;
  std::shared_ptr<const filter::SafetyFilter> filter_;
  ExperimentResult res_;
  Scratch scratch_;
  std::map<std::string, double> spread_seconds_;  // stage-2 runs done by the ranks: seconds each
  std::vector<std::pair<std::string, std::string>> transfer_sections_;  // (heading, Markdown) per game
  std::vector<eval::ReportInput::File> transfer_files_;
  std::vector<Ablation> ablations_;                                     // experiment.ablations, resolved
  std::map<std::string, std::pair<std::string, std::string>> ablation_filter_;  // id -> (filter folder, hash)
  std::vector<std::pair<std::string, std::string>> ablation_sections_;  // (heading, Markdown) per game
};

}  // namespace

ExperimentResult run_experiment(const ExperimentSetup& setup) {
  Experiment e(setup);
  return e.run();
}

}  // namespace s2c::experiment
