// filter_check: the deployed decision path (task policy + safety filter) as a
// small program that runs the same on x86 and on the robot's CPU (aarch64,
// cross-built by tests/cross/aarch64 and run under qemu-aarch64), so the two
// builds' decisions can be compared state by state (tests/cross/run.sh).
//
//   filter_check make DIR --robot go2|planar [--states N] [--seed S] [--set KEY=VALUE]...
//       Random-weight networks at the robot's sizes, saved as the deployed
//       files: DIR/filter/ (SafetyNetworks::save), DIR/policy.ckpt (a
//       TaskPolicy under "seat0"), DIR/filter_params.txt (the --set
//       overrides of the default FilterParams, KEY=VALUE lines, e.g.
//       kind=shield; parsed here through FilterParams::visit, so the
//       checker needs no yaml-cpp on the robot), and
//       DIR/states.txt: N recorded states that exercise all three filter
//       modes (about a third each).
//   filter_check run DIR OUT
//       Loads DIR/filter (filter::load_filter with DIR/filter_params.txt)
//       and DIR/policy.ckpt (TaskPolicy::load), and writes for every state
//       of DIR/states.txt the policy's action, the filter's mode,
//       iterations, Q^(x, u_task), V(x), the threshold tau, Q^(x, u_executed)
//       (RobustValue) and the executed action to OUT.
//   filter_check compare A B [--action-tol T] [--value-tol T] [--projection-tol T]
//       Exit 0 when the decision files A and B agree (tests/cross/run.sh
//       says why these tolerances):
//         every state: the same mode; the policy's action within
//           --action-tol (absolute: actions are in [-1, 1]); Q^, V and tau
//           within --value-tol relative (|a - b| <= T (1 + |a|))
//         pass, fallback: the executed action within --action-tol
//         projected: in each file Q^(x, u_executed) >= tau (certified, to
//           --value-tol), and the two executed actions within
//           --projection-tol (the search's feasibility tests sit on the
//           constraint Q^ = tau by construction, so a last-bit difference
//           can end the search on a neighbouring iterate)
//       and all three modes occur. Otherwise prints the first
//       disagreements and exits 1.
//
// Sizes (those of app/bench_filter.cpp and the shipped experiment configs):
//   go2:    filter obs 62, act 12, opp 3, critic 3 x 256 ELU, fallback and
//           adversary 3 x 512 ELU; policy obs 63, actor 512-256-128 ELU
//   planar: filter obs 20, act 3, opp 3, critic 2 x 128, actors 3 x 64 ELU;
//           policy obs 27, actor 64-64 tanh
//
// How `make` gets all three modes from random networks: both critics' output
// biases are shifted by the same amount so that V(x) < 0 (nothing certified:
// fallback) for about a third of the observations; proposals are the
// fallback's action plus noise of a random scale (small: pass, large:
// projected or fallback), and states are kept until each mode has its share.
// A state is kept only when its mode is stable under a relative perturbation
// of 1e-6 of the observation: a proposal whose Q^ ties the threshold, or an
// observation whose V ties it, would flip under any rounding difference, and
// the modes are compared exactly.
//
// Bad input (a file, a flag) is one line on stderr and exit code 2.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "backend/base/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/rng.h"
#include "backend/filter/filter.h"
#include "backend/filter/learned.h"
#include "backend/filter/networks.h"
#include "backend/nn/checkpoint.h"
#include "backend/policy/task_policy.h"

using namespace s2c;

namespace {

struct Sizes {
  std::string robot;
  int obs, act, opp;
  std::vector<int> critic, actor;
  int policy_obs;
  std::vector<int> policy_hidden;
  nn::Activation policy_act;
};

Sizes sizes_for(const std::string& robot) {
  if (robot == "go2")
    return {"go2", 62, 12, 3, {256, 256, 256}, {512, 512, 512}, 63, {512, 256, 128}, nn::Activation::elu};
  if (robot == "planar")
    return {"planar", 20, 3, 3, {128, 128}, {64, 64, 64}, 27, {64, 64}, nn::Activation::tanh};
  throw_input("filter_check make", "--robot", robot, "expected go2 or planar");
}

// A frozen normalizer with random statistics (so normalization is exercised).
nn::RunningNormalizer random_normalizer(int dim, Rng& rng) {
  Eigen::VectorXd mean(dim), var(dim);
  for (int i = 0; i < dim; ++i) {
    mean[i] = 0.5 * rng.normal();
    var[i] = rng.uniform(0.25, 4.0);
  }
  nn::RunningNormalizer n(dim);
  n.set_state(1e6, mean, var);
  n.set_frozen(true);
  return n;
}

std::vector<float> raw_observation(const nn::RunningNormalizer& norm, Rng& rng) {
  const int dim = int(norm.mean().size());
  std::vector<float> x(static_cast<size_t>(dim));
  for (int i = 0; i < dim; ++i)
    x[size_t(i)] = float(norm.mean()[i] + std::sqrt(norm.var()[i]) * rng.normal());
  return x;
}

std::string fmt(float v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", double(v));  // 9 digits: a float round-trips exactly
  return b;
}

// --- text files: one record per line, numbers separated by spaces ----------

struct Table {
  std::string header;
  std::vector<std::vector<std::string>> rows;
};

Table read_table(const std::string& path, const std::string& magic) {
  std::istringstream in(read_file(path));
  Table t;
  std::string line;
  if (!std::getline(in, line) || line.rfind(magic, 0) != 0)
    throw InputError(path + ": line 1: expected a '" + magic + "' header");
  t.header = line;
  for (int ln = 2; std::getline(in, line); ++ln) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    std::vector<std::string> f;
    for (std::string w; ls >> w;) f.push_back(w);
    t.rows.push_back(std::move(f));
  }
  return t;
}

float parse_float(const std::string& s, const std::string& where) {
  char* end = nullptr;
  const float v = std::strtof(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v)) throw_input(where, "value", s, "expected a finite number");
  return v;
}

std::vector<int> header_ints(const Table& t, const std::string& path, size_t count) {
  std::istringstream hs(t.header);
  std::string magic;
  hs >> magic;
  std::vector<int> v;
  for (int x; hs >> x;) v.push_back(x);
  if (v.size() != count) throw_input(path, "header", t.header, "expected " + std::to_string(count) + " sizes");
  for (int x : v)
    if (x < 0 || x > nn::kMaxMlpWidth) throw_input(path, "header", t.header, "sizes out of range");
  return v;
}

// --- make --------------------------------------------------------------------

struct Decided {
  filter::Decision d;
  std::vector<float> executed;
};

Decided decide(const filter::SafetyFilter& f, const float* obs, const float* proposed) {
  Decided r;
  r.executed.resize(size_t(f.action_dim()));
  auto scratch = f.make_scratch();
  auto state = f.make_state();
  r.d = f.apply(obs, proposed, r.executed.data(), scratch.get(), state.get());
  return r;
}

// Applies KEY=VALUE to the scalar keys of FilterParams through its visit()
// (config::Visitor is an interface of backend/base/config.h; its YAML
// implementation lives in config.cpp, which this checker does not link).
class SetVisitor final : public config::Visitor {
 public:
  SetVisitor(std::string key, std::string value, std::string where)
      : key_(std::move(key)), text_(std::move(value)), where_(std::move(where)) {}
  bool found() const { return found_; }
  void value(const char* k, double& v, double lo, double hi, const char*) override {
    if (!match(k)) return;
    char* end = nullptr;
    const double x = std::strtod(text_.c_str(), &end);
    if (text_.empty() || *end != '\0' || !(x >= lo && x <= hi)) bad("a number in " + fmt(float(lo)) + ".." + fmt(float(hi)));
    v = x;
  }
  void value(const char* k, int& v, int lo, int hi, const char*) override {
    int64_t x = v;
    value_i64(k, x, lo, hi);
    v = int(x);
  }
  void value(const char* k, int64_t& v, int64_t lo, int64_t hi, const char*) override { value_i64(k, v, lo, hi); }
  void value(const char* k, bool& v, const char*) override {
    if (!match(k)) return;
    if (text_ != "true" && text_ != "false") bad("true or false");
    v = text_ == "true";
  }
  void value(const char* k, std::string& v, const std::vector<std::string>& choices, const char*) override {
    if (!match(k)) return;
    if (!choices.empty() && std::find(choices.begin(), choices.end(), text_) == choices.end()) {
      std::string list;
      for (const auto& c : choices) list += (list.empty() ? "" : " | ") + c;
      bad("one of " + list);
    }
    v = text_;
  }
  void value(const char* k, std::vector<int>&, int, int, const char*) override { list(k); }
  void value(const char* k, std::vector<double>&, double, double, const char*) override { list(k); }
  void value(const char* k, std::vector<std::string>&, const std::vector<std::string>&, const char*) override {
    list(k);
  }
  void begin(const char*, const char*) override { ++depth_; }
  void end() override { --depth_; }

 private:
  bool match(const char* k) {
    if (depth_ != 0 || key_ != k) return false;
    found_ = true;
    return true;
  }
  void value_i64(const char* k, int64_t& v, int64_t lo, int64_t hi) {
    if (!match(k)) return;
    char* end = nullptr;
    const long long x = std::strtoll(text_.c_str(), &end, 10);
    if (text_.empty() || *end != '\0' || x < lo || x > hi)
      bad("an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
    v = x;
  }
  void list(const char* k) {
    if (match(k)) bad("a scalar (list keys cannot be set here)");
  }
  [[noreturn]] void bad(const std::string& expected) { throw_input(where_, key_, text_, "expected " + expected); }
  std::string key_, text_, where_;
  int depth_ = 0;
  bool found_ = false;
};

void apply_sets(const std::vector<std::string>& sets, filter::FilterParams& p, const std::string& where) {
  for (const std::string& a : sets) {
    const size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0) throw_input(where, "--set", a, "expected KEY=VALUE");
    SetVisitor v(a.substr(0, eq), a.substr(eq + 1), where);
    p.visit(v);
    if (!v.found()) throw_input(where, "--set", a, "no such filter parameter");
  }
}

filter::FilterParams load_params(const std::string& dir) {
  const std::string path = dir + "/filter_params.txt";
  std::istringstream in(read_file(path));
  std::vector<std::string> sets;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') sets.push_back(line);
  filter::FilterParams p;
  apply_sets(sets, p, path);
  return p;
}

int cmd_make(const std::string& dir, const std::string& robot, long count, uint64_t seed,
             const std::vector<std::string>& overrides) {
  const Sizes s = sizes_for(robot);
  filter::FilterParams params;
  apply_sets(overrides, params, "filter_check make");
  Rng rng(seed);
  using nn::Activation;
  auto nets = std::make_shared<filter::SafetyNetworks>();
  nets->meta.robot = s.robot;
  nets->meta.opponent = "planar";
  nets->meta.variant = "symmetric";
  nets->meta.obs_dim = s.obs;
  nets->meta.act_dim = s.act;
  nets->meta.opp_dim = s.opp;
  nets->critic1 = nn::Mlp(nn::MlpSpec::make(s.obs + s.act + s.opp, s.critic, 1, Activation::elu));
  nets->critic2 = nn::Mlp(nn::MlpSpec::make(s.obs + s.act + s.opp, s.critic, 1, Activation::elu));
  nets->fallback = nn::Mlp(nn::MlpSpec::make(s.obs, s.actor, 2 * s.act, Activation::elu));
  nets->adversary = nn::Mlp(nn::MlpSpec::make(s.obs + s.act, s.actor, 2 * s.opp, Activation::elu));
  for (nn::Mlp* m : {&nets->critic1, &nets->critic2, &nets->fallback, &nets->adversary})
    m->init_orthogonal(rng, 1.0, 1.0);
  nets->norm = random_normalizer(s.obs, rng);

  // Shift the critics so that V(x) < 0 on about a third of the observations.
  {
    filter::RobustValue rv(*nets);
    std::vector<float> vs, u(static_cast<size_t>(s.act));
    for (int i = 0; i < 600; ++i) {
      auto x = raw_observation(nets->norm, rng);
      rv.set_obs(x.data());
      vs.push_back(rv.value(u.data()));
    }
    std::nth_element(vs.begin(), vs.begin() + vs.size() / 3, vs.end());
    const float b = -vs[vs.size() / 3];
    for (nn::Mlp* q : {&nets->critic1, &nets->critic2}) q->bias(q->layers() - 1)[0] += b;
  }
  nets->validate("filter_check make");

  nn::Mlp actor(nn::MlpSpec::make(s.policy_obs, s.policy_hidden, s.act, s.policy_act));
  actor.init_orthogonal(rng, std::sqrt(2.0), 1.0);
  policy::PolicyMeta pm;
  pm.method = "s2c";
  pm.robot = s.robot;
  pm.variant = "symmetric";
  pm.obs_dim = s.policy_obs;
  pm.act_dim = s.act;
  const nn::RunningNormalizer pnorm = random_normalizer(s.policy_obs, rng);
  policy::TaskPolicy pol(pm, actor, Eigen::VectorXf::Constant(s.act, -0.5f), pnorm);

  // States, a third of each mode, each stable under a small perturbation.
  auto filt = filter::make_filter(params, nets, s.obs, s.act);
  filter::RobustValue rv(*nets);
  const long quota[3] = {count - 2 * (count / 3), count / 3, count / 3};
  long have[3] = {0, 0, 0}, tried = 0, unstable = 0;
  std::string text = "s2c-cross-states " + std::to_string(s.policy_obs) + " " + std::to_string(s.obs) + " " +
                     std::to_string(s.act) + "\n";
  std::vector<float> u_safe(static_cast<size_t>(s.act)), proposed(static_cast<size_t>(s.act));
  const long max_tries = 100 * count + 1000;
  while (have[0] + have[1] + have[2] < count) {
    if (++tried > max_tries) {
      std::fprintf(stderr, "filter_check make: %s: %ld candidates gave only %ld pass, %ld projected, %ld fallback\n",
                   s.robot.c_str(), max_tries, have[0], have[1], have[2]);
      return 1;
    }
    auto x = raw_observation(nets->norm, rng);
    rv.set_obs(x.data());
    rv.value(u_safe.data());
    const double scale = rng.uniform(0.0, 1.5);
    for (int i = 0; i < s.act; ++i)
      proposed[size_t(i)] = std::clamp(float(u_safe[size_t(i)] + scale * rng.normal()), -1.f, 1.f);
    const Decided base = decide(*filt, x.data(), proposed.data());
    const int m = int(base.d.mode);
    if (have[m] >= quota[m]) continue;
    bool stable = true;
    for (int k = 0; k < 2 && stable; ++k) {
      std::vector<float> xp = x;
      for (float& v : xp) v *= float(1.0 + 1e-6 * (rng.uniform() < 0.5 ? -1 : 1));
      stable = decide(*filt, xp.data(), proposed.data()).d.mode == base.d.mode;
    }
    if (!stable) {
      ++unstable;
      continue;
    }
    ++have[m];
    // The policy observation: its own layout, drawn from its normalizer.
    auto po = raw_observation(pnorm, rng);
    std::string line;
    for (float v : po) line += fmt(v) + " ";
    for (float v : x) line += fmt(v) + " ";
    for (int i = 0; i < s.act; ++i) line += fmt(proposed[size_t(i)]) + (i + 1 < s.act ? " " : "\n");
    text += line;
  }
  nets->save(dir + "/filter");
  std::string sets = "# filter_check: FilterParams overrides of this case (KEY=VALUE)\n";
  for (const std::string& a : overrides) sets += a + "\n";
  write_file_atomic(dir + "/filter_params.txt", sets);
  nn::Checkpoint ck;
  pol.save(ck, "seat0");
  ck.save(dir + "/policy.ckpt");
  write_file_atomic(dir + "/states.txt", text);
  std::printf("filter_check make: %s: %ld states (%ld pass, %ld projected, %ld fallback) from %ld candidates, "
              "%ld rejected as unstable, in %s\n",
              s.robot.c_str(), count, have[0], have[1], have[2], tried, unstable, dir.c_str());
  return 0;
}

// --- run ---------------------------------------------------------------------

int cmd_run(const std::string& dir, const std::string& out_path) {
  const filter::FilterParams params = load_params(dir);
  filter::FilterMeta want;  // any robot and opponent; the layout must match
  auto filt = filter::load_filter(dir + "/filter", params, want);
  const auto nets = filter::SafetyNetworks::load(dir + "/filter");
  filter::RobustValue rv(*nets);  // Q^ at the executed action
  const std::string ck_path = dir + "/policy.ckpt";
  const policy::TaskPolicy pol = policy::TaskPolicy::load(nn::Checkpoint::load(ck_path), "seat0");
  const std::string states = dir + "/states.txt";
  const Table t = read_table(states, "s2c-cross-states");
  const std::vector<int> dims = header_ints(t, states, 3);
  const int P = dims[0], O = dims[1], A = dims[2];
  if (P != pol.meta().obs_dim)
    throw_input(states, "policy obs dim", std::to_string(P), "the policy takes " + std::to_string(pol.meta().obs_dim));
  if (O != filt->obs_dim() || A != filt->action_dim())
    throw_input(states, "filter obs/act dims", std::to_string(O) + "/" + std::to_string(A),
                "the filter takes " + std::to_string(filt->obs_dim()) + "/" + std::to_string(filt->action_dim()));
  auto scratch = filt->make_scratch();
  auto state = filt->make_state();
  policy::TaskPolicy::Scratch ps;
  std::vector<float> po(static_cast<size_t>(P)), fo(static_cast<size_t>(O)), prop(static_cast<size_t>(A)),
      act(static_cast<size_t>(pol.meta().act_dim)), exec(static_cast<size_t>(A));
  std::string text = "s2c-cross-decisions " + std::to_string(pol.meta().act_dim) + " " + std::to_string(A) + "\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const auto& f = t.rows[r];
    const std::string where = states + ": line " + std::to_string(r + 2);
    if (f.size() != size_t(P + O + A))
      throw_input(where, "fields", std::to_string(f.size()), "expected " + std::to_string(P + O + A) + " numbers");
    for (int i = 0; i < P; ++i) po[size_t(i)] = parse_float(f[size_t(i)], where);
    for (int i = 0; i < O; ++i) fo[size_t(i)] = parse_float(f[size_t(P + i)], where);
    for (int i = 0; i < A; ++i) prop[size_t(i)] = parse_float(f[size_t(P + O + i)], where);
    pol.act1(po.data(), act.data(), ps);
    if (state) state->reset();  // recorded states are independent decisions
    const filter::Decision d = filt->apply(fo.data(), prop.data(), exec.data(), scratch.get(), state.get());
    rv.set_obs(fo.data());
    const float q_exec = rv.q_hat(exec.data());
    text += std::to_string(r) + " " + filter::mode_name(d.mode) + " " + std::to_string(d.iterations) + " " +
            fmt(d.q_hat) + " " + fmt(d.value) + " " + fmt(d.threshold) + " " + fmt(q_exec);
    for (float v : act) text += " " + fmt(v);
    for (float v : exec) text += " " + fmt(v);
    text += "\n";
  }
  write_file_atomic(out_path, text);
  std::printf("filter_check run: %zu states of %s -> %s\n", t.rows.size(), dir.c_str(), out_path.c_str());
  return 0;
}

// --- compare -----------------------------------------------------------------

struct Tolerances {
  double action = 1e-5, value = 1e-5, projection = 2e-2;
};

int cmd_compare(const std::string& a_path, const std::string& b_path, const Tolerances& tol) {
  const Table a = read_table(a_path, "s2c-cross-decisions"), b = read_table(b_path, "s2c-cross-decisions");
  const std::vector<int> da = header_ints(a, a_path, 2), db = header_ints(b, b_path, 2);
  if (da != db) throw_input(b_path, "header", b.header, "differs from " + a_path + " ('" + a.header + "')");
  if (a.rows.size() != b.rows.size())
    throw_input(b_path, "states", std::to_string(b.rows.size()), a_path + " has " + std::to_string(a.rows.size()));
  // index mode iterations q_hat value threshold q_exec | policy action (P) | executed (A)
  const size_t P = size_t(da[0]), A = size_t(da[1]), head = 7, fields = head + P + A;
  long bad = 0, modes[3] = {0, 0, 0}, proj_close = 0, proj_iter = 0;
  double max_pol = 0, max_val = 0, max_exec = 0, max_proj = 0;
  for (size_t r = 0; r < a.rows.size(); ++r) {
    const auto &x = a.rows[r], &y = b.rows[r];
    const std::string wa = a_path + ": line " + std::to_string(r + 2), wb = b_path + ": line " + std::to_string(r + 2);
    if (x.size() != fields) throw_input(wa, "fields", std::to_string(x.size()), "expected " + std::to_string(fields));
    if (y.size() != fields) throw_input(wb, "fields", std::to_string(y.size()), "expected " + std::to_string(fields));
    auto fx = [&](size_t i) { return double(parse_float(x[i], wa)); };
    auto fy = [&](size_t i) { return double(parse_float(y[i], wb)); };
    std::string why;
    if (x[0] != y[0]) why += " index " + x[0] + " vs " + y[0] + ";";
    if (x[1] != y[1]) why += " mode " + x[1] + " vs " + y[1] + ";";
    const bool projected = x[1] == "projected" && y[1] == "projected";
    for (int m = 0; m < 3; ++m)
      if (x[1] == filter::mode_name(filter::Mode(m))) ++modes[m];
    if (projected && x[2] != y[2]) ++proj_iter;
    // Q^, V, tau: relative.
    const char* vnames[] = {"q_hat", "value", "threshold"};
    for (size_t i = 3; i < 6; ++i) {
      const double e = std::fabs(fx(i) - fy(i)) / (1 + std::fabs(fx(i)));
      max_val = std::max(max_val, e);
      if (e > tol.value) why += std::string(" ") + vnames[i - 3] + " " + x[i] + " vs " + y[i] + ";";
    }
    for (size_t i = head; i < head + P; ++i) {
      const double e = std::fabs(fx(i) - fy(i));
      max_pol = std::max(max_pol, e);
      if (e > tol.action) why += " policy[" + std::to_string(i - head) + "] " + x[i] + " vs " + y[i] + ";";
    }
    if (projected) {
      // Certified in each build: Q^(x, u_executed) >= tau.
      if (fx(6) < fx(5) - tol.value * (1 + std::fabs(fx(5)))) why += " not certified in A: Q^ " + x[6] + " < tau " + x[5] + ";";
      if (fy(6) < fy(5) - tol.value * (1 + std::fabs(fy(5)))) why += " not certified in B: Q^ " + y[6] + " < tau " + y[5] + ";";
    }
    double worst = 0;
    for (size_t i = head + P; i < fields; ++i) {
      const double e = std::fabs(fx(i) - fy(i));
      worst = std::max(worst, e);
      if (e > (projected ? tol.projection : tol.action))
        why += " executed[" + std::to_string(i - head - P) + "] " + x[i] + " vs " + y[i] + ";";
    }
    if (projected) {
      max_proj = std::max(max_proj, worst);
      if (worst <= tol.action) ++proj_close;
    } else {
      max_exec = std::max(max_exec, worst);
    }
    if (!why.empty() && ++bad <= 10) std::printf("  state %zu differs:%s\n", r, why.c_str());
  }
  std::printf("compared %zu states (%ld pass, %ld projected, %ld fallback)\n"
              "  max |d policy action| %.3g, max rel d Q^/V/tau %.3g, max |d executed| pass+fallback %.3g"
              " (tolerances %.3g, %.3g relative, %.3g)\n"
              "  projected: max |d executed| %.3g (tolerance %.3g; both certified); %ld of %ld within %.3g,"
              " %ld with another iteration count\n",
              a.rows.size(), modes[0], modes[1], modes[2], max_pol, max_val, max_exec, tol.action, tol.value,
              tol.action, max_proj, tol.projection, proj_close, modes[1], tol.action, proj_iter);
  int rc = 0;
  if (bad) {
    std::printf("FAIL: %ld of %zu states disagree between %s and %s\n", bad, a.rows.size(), a_path.c_str(),
                b_path.c_str());
    rc = 1;
  }
  for (int m = 0; m < 3; ++m)
    if (modes[m] == 0) {
      std::printf("FAIL: no state of %s takes mode '%s'\n", a_path.c_str(), filter::mode_name(filter::Mode(m)));
      rc = 1;
    }
  return rc;
}

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "filter_check: %s\n"
               "usage: filter_check make DIR --robot go2|planar [--states N] [--seed S] [--set KEY=VALUE]...\n"
               "       filter_check run DIR OUT\n"
               "       filter_check compare A B [--action-tol T] [--value-tol T] [--projection-tol T]\n",
               why.c_str());
  std::exit(2);
}

double number_flag(const std::string& flag, const char* text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (*text == '\0' || *end != '\0' || !(v >= lo && v <= hi))
    throw_input("filter_check", flag, text, "expected a number in " + fmt(float(lo)) + ".." + fmt(float(hi)));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> pos;
    std::string robot;
    long states = 10000;
    uint64_t seed = 1;
    std::vector<std::string> overrides;
    Tolerances tol;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a.rfind("--", 0) == 0) {
        if (i + 1 >= argc) usage(a + " needs a value");
        const char* v = argv[++i];
        if (a == "--robot") robot = v;
        else if (a == "--states") states = long(number_flag(a, v, 3, 1e7));
        else if (a == "--seed") seed = uint64_t(number_flag(a, v, 0, 1e15));
        else if (a == "--set") overrides.push_back(v);
        else if (a == "--action-tol") tol.action = number_flag(a, v, 0, 2);
        else if (a == "--value-tol") tol.value = number_flag(a, v, 0, 1);
        else if (a == "--projection-tol") tol.projection = number_flag(a, v, 0, 2);
        else usage("unknown flag " + a);
      } else {
        pos.push_back(a);
      }
    }
    if (pos.empty()) usage("no command");
    if (pos[0] == "make" && pos.size() == 2) {
      if (robot.empty()) usage("make needs --robot");
      return cmd_make(pos[1], robot, states, seed, overrides);
    }
    if (pos[0] == "run" && pos.size() == 3) return cmd_run(pos[1], pos[2]);
    if (pos[0] == "compare" && pos.size() == 3) return cmd_compare(pos[1], pos[2], tol);
    usage("bad command line");
  } catch (const InputError& e) {
    std::fprintf(stderr, "filter_check: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "filter_check: %s\n", e.what());
    return 1;
  }
}
