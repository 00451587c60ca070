// Small, fast training setups shared by the training tests.
#pragma once

#include <filesystem>
#include <string>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "training/ppo/trainer.h"

namespace s2c::test {

inline std::string fresh_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("s2c_train_" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

// Asymmetric planar game, the attacker learns against a scripted defender.
inline ppo::TrainSetup attacker_setup(const std::string& defender, const std::string& method,
                                      int64_t iterations) {
  ppo::TrainSetup s;
  s.rules.variant = "asymmetric";
  s.train.method = method;
  s.train.players = {"learn", defender};
  s.train.ppo.num_envs = 64;
  s.train.ppo.rollout_steps = 64;
  s.train.ppo.iterations = iterations;
  s.train.ppo.lr = 1e-3;
  s.train.ppo.epochs = 8;
  s.train.ppo.threads = 2;
  s.train.checkpoint_every = 10;
  s.train.shaping = {2.0, 0.5, 1.0};
  s.config_yaml = "test " + method + " " + defender + " " + std::to_string(iterations);
  return s;
}

// Column `name` of DIR/log.csv as numbers.
inline std::vector<double> log_column(const std::string& dir, const std::string& name) {
  auto rows = csv_parse(read_file(dir + "/log.csv"));
  std::vector<double> out;
  size_t col = 0;
  while (col < rows[0].size() && rows[0][col] != name) ++col;
  if (col == rows[0].size()) return out;
  for (size_t r = 1; r < rows.size(); ++r) out.push_back(std::stod(rows[r][col]));
  return out;
}

inline double mean_of(const std::vector<double>& v, size_t from, size_t to) {
  double s = 0;
  size_t n = 0;
  for (size_t i = from; i < to && i < v.size(); ++i, ++n) s += v[i];
  return n ? s / double(n) : 0.0;
}

}  // namespace s2c::test
