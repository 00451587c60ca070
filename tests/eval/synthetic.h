// Synthetic tournaments for the evaluation tests (and a scratch folder): a pool of (method, seed)
// players with Bradley–Terry strengths, violation rates and filter
// interventions, playing every pair in both seats. Deterministic in `seed`.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "backend/base/rng.h"
#include "training/eval/games.h"

namespace s2c::test {

// A scratch folder under the system temp dir, removed when the test passed
// (kept for inspection when it failed).
struct ScratchDir {
  std::string path;
  explicit ScratchDir(const std::string& name)
      : path((std::filesystem::temp_directory_path() /
              ("s2c_eval_" + name + "_" + std::to_string(::getpid())))
                 .string()) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    if (!::testing::Test::HasFailure()) {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};

struct SynthMethod {
  std::string name;
  double strength;   // Elo-like: P(i beats j) = 1 / (1 + 10^((s_j - s_i) / 400)) among decided games
  double violation;  // probability of a violation in a game
};

inline std::vector<SynthMethod> paper_like_methods() {
  return {{"s2c", 140, 0.10},   {"et", 40, 0.16},    {"nom", 30, 0.24},   {"cpo", -60, 0.35},
          {"lag", -60, 0.31},   {"et+f", 20, 0.12},  {"nom+f", 35, 0.11}, {"cpo+f", -40, 0.16},
          {"lag+f", -20, 0.09}};
}

// Every (method, seed) against every other player (i < j in pool order), in
// both seats, `episodes` games per seat. In the symmetric game a share of the
// games are draws (time out); the asymmetric game has none, and the attacker
// (seat 0) is favoured by `attacker_edge` Elo points.
inline std::vector<eval::GameRecord> synthetic_games(const std::vector<SynthMethod>& methods, int seeds,
                                                     int episodes, bool symmetric, uint64_t seed,
                                                     double attacker_edge = 60) {
  struct P {
    eval::Player p;
    double s, v;
    bool filtered;
  };
  Rng rng(seed);
  std::vector<P> pool;
  for (const auto& m : methods)
    for (int k = 0; k < seeds; ++k)
      pool.push_back({{m.name, k}, m.strength + rng.normal(0, 15), m.violation, eval::is_filtered_variant(m.name) ||
                                                                                     m.name == "s2c"});
  std::vector<eval::GameRecord> out;
  for (size_t i = 0; i < pool.size(); ++i)
    for (size_t j = i + 1; j < pool.size(); ++j)
      for (int seat = 0; seat < 2; ++seat)
        for (int e = 0; e < episodes; ++e) {
          eval::GameRecord g;
          g.row = pool[i].p;
          g.col = pool[j].p;
          g.row_seat = seat;
          g.episode = e;
          g.start_seed = derive_seed(seed, i * 1000 + j, uint64_t(seat * 100000 + e));
          g.steps = 100 + int64_t(rng.below(400));
          g.row_interventions = pool[i].filtered ? int64_t(rng.below(30)) : 0;
          g.col_interventions = pool[j].filtered ? int64_t(rng.below(30)) : 0;
          const bool rv = rng.uniform() < pool[i].v, cv = rng.uniform() < pool[j].v;
          g.row_violation = rv;
          g.col_violation = cv;
          if (rv || cv) {
            // The one at fault loses at once; with both in violation, pick one.
            const bool row_fault = rv && (!cv || rng.uniform() < 0.5);
            g.fault = row_fault ? eval::Side::row : eval::Side::col;
            g.winner = row_fault ? eval::Side::col : eval::Side::row;
            g.cause = rng.uniform() < 0.5 ? "contact" : (rng.uniform() < 0.5 ? "fell" : "out_of_bounds");
            out.push_back(g);
            continue;
          }
          if (symmetric && rng.uniform() < 0.15) {
            g.winner = eval::Side::none;
            g.cause = "time_out";
            out.push_back(g);
            continue;
          }
          double edge = symmetric ? 0 : (seat == 0 ? attacker_edge : -attacker_edge);
          double p = 1 / (1 + std::pow(10.0, (pool[j].s - pool[i].s - edge) / 400));
          const bool row_wins = rng.uniform() < p;
          g.winner = row_wins ? eval::Side::row : eval::Side::col;
          // Asymmetric: the defender wins at time out.
          const bool row_attacks = seat == 0;
          g.cause = (!symmetric && (row_wins != row_attacks)) ? "time_out" : "touchdown";
          out.push_back(g);
        }
  return out;
}

}  // namespace s2c::test
