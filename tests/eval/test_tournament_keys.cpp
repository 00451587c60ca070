// The tournament's config keys experiment.tournament_actions and
// experiment.start_jitter: defaults that keep today's games, the values the
// loader accepts and refuses, and every shipped experiment config lists both
// at their defaults.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "backend/base/config.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "training/experiment/config.h"

using namespace s2c;

namespace {
struct OnlyExperiment {
  experiment::ExperimentConfig experiment;
  void visit(config::Visitor& v) { config::section(v, "experiment", experiment, ""); }
};
}  // namespace

TEST(TournamentKeys, DefaultsAreMeanActionsAndNoJitter) {
  experiment::ExperimentConfig e;
  EXPECT_EQ(e.tournament_actions, "mean");
  EXPECT_EQ(e.start_jitter, 0.0);
  OnlyExperiment c;
  config::load_text("experiment:\n  tournament_actions: sampled\n  start_jitter: 0.25\n", "t.yaml", c);
  EXPECT_EQ(c.experiment.tournament_actions, "sampled");
  EXPECT_DOUBLE_EQ(c.experiment.start_jitter, 0.25);
}

TEST(TournamentKeys, BadValuesNameTheKey) {
  for (const char* text : {"experiment:\n  tournament_actions: greedy\n", "experiment:\n  start_jitter: -0.1\n",
                           "experiment:\n  start_jitter: 9\n"}) {
    OnlyExperiment c;
    try {
      config::load_text(text, "t.yaml", c);
      FAIL() << "accepted: " << text;
    } catch (const InputError& e) {
      const std::string w = e.what();
      EXPECT_TRUE(w.find("tournament_actions") != std::string::npos || w.find("start_jitter") != std::string::npos)
          << w;
    }
  }
}

TEST(TournamentKeys, EveryShippedConfigListsThem) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(std::string(S2C_SOURCE_DIR) + "/assets/experiments")) {
    if (f.path().extension() != ".yaml") continue;
    ++n;
    const std::string text = read_file(f.path().string());
    // The paper-budget configs sample their tournament actions (with mean
    // actions nearly every cell had one winner); the others keep the default.
    const bool paper = f.path().stem().string().size() > 6 &&
                       f.path().stem().string().substr(f.path().stem().string().size() - 6) == "-paper";
    EXPECT_NE(text.find(paper ? "\n  tournament_actions: sampled " : "\n  tournament_actions: mean "),
              std::string::npos)
        << f.path();
    EXPECT_NE(text.find("\n  start_jitter: 0 "), std::string::npos) << f.path();
  }
  EXPECT_GE(n, 6);
}
