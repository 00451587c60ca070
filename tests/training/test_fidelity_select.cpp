// Fidelity of stage 2's checkpoint selection: each seat's snapshot is chosen
// by its payoff against a fixed reference set, not by the self-play payoff of
// the training window (the same episodes for both seats, payoff_0 = -payoff_1,
// so the seats were picked at the argmax and the argmin of one noisy series).
#include <gtest/gtest.h>

#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "tests/training/train_fixtures.h"

using namespace s2c;

TEST(FidelitySelect, EachSeatByPayoffAgainstAFixedReferenceSet) {
  ppo::TrainSetup s;
  s.rules.variant = "symmetric";
  s.train.method = "et";
  s.train.players = {"learn", "learn"};
  s.train.ppo.num_envs = 16;
  s.train.ppo.rollout_steps = 32;
  s.train.ppo.iterations = 12;
  s.train.ppo.threads = 2;
  s.train.checkpoint_every = 2;
  s.train.select.games = 2;
  s.train.select.snapshots = 2;
  s.config_yaml = "fidelity select";
  s.out_dir = test::fresh_dir("fidelity_select");
  ASSERT_TRUE(ppo::train(s).complete);

  auto rows = csv_parse(read_file(s.out_dir + "/checkpoints/selection.csv"));
  ASSERT_GT(rows.size(), 1u);
  ASSERT_EQ(rows[0], (std::vector<std::string>{"iteration", "seat", "reference", "games", "payoff"}));
  // seat -> candidate iteration -> references faced, and the mean payoff.
  std::array<std::map<int64_t, std::vector<std::string>>, 2> refs;
  std::array<std::map<int64_t, double>, 2> sum;
  for (size_t r = 1; r < rows.size(); ++r) {
    const int seat = std::stoi(rows[r][1]);
    const int64_t it = std::stoll(rows[r][0]);
    EXPECT_EQ(rows[r][3], "2");
    refs[size_t(seat)][it].push_back(rows[r][2]);
    sum[size_t(seat)][it] += std::stod(rows[r][4]);
  }
  auto j = nlohmann::json::parse(read_file(s.out_dir + "/train.json"));
  for (int p = 0; p < 2; ++p) {
    SCOPED_TRACE("seat " + std::to_string(p));
    ASSERT_EQ(refs[size_t(p)].size(), 6u) << "every snapshot is a candidate";
    const auto& first = refs[size_t(p)].begin()->second;
    // The other seat's snapshots at the middle and the end, and its default strategy.
    const std::string q = "seat" + std::to_string(1 - p) + "@";
    EXPECT_EQ(first, (std::vector<std::string>{q + "6", q + "12", "goal"}));
    for (const auto& [it, r] : refs[size_t(p)]) EXPECT_EQ(r, first) << "the same set for every candidate";
    int64_t best = -1;
    double best_v = -1e300;
    for (const auto& [it, v] : sum[size_t(p)])
      if (v > best_v + 1e-9) {
        best_v = v;
        best = it;
      }
    const auto& sel = j.at("selected").at("seat" + std::to_string(p));
    EXPECT_EQ(sel.at("rule"), "reference");
    EXPECT_EQ(sel.at("iteration").get<int64_t>(), best);
    EXPECT_NEAR(sel.at("reference_payoff").get<double>(), best_v / 3.0, 1e-3);
  }
}
