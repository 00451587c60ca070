// Training curves: reading logs, finding them in a training folder, and the
// mean ± std band over seeds.
#include <gtest/gtest.h>

#include <filesystem>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "synthetic.h"
#include "training/eval/curves.h"

using namespace s2c;
using namespace s2c::eval;

TEST(Curves, ReadsRequiredColumnsInAnyOrder) {
  auto c = parse_training_curve(
      "env_steps,iteration,extra,win_rate,safe_rate,mean_return\n"
      "2000,2,x,0.5,0.9,1.5\n"
      "0,0,y,,nan,0.1\n"
      "1000,1,z,0.25,0.8,1\n",
      "log.csv", "s2c", 3);
  EXPECT_EQ(c.method, "s2c");
  EXPECT_EQ(c.seed, 3);
  ASSERT_EQ(c.points.size(), 3u);
  EXPECT_EQ(c.points[0].iteration, 0);  // sorted by env_steps
  EXPECT_TRUE(std::isnan(c.points[0].win_rate));
  EXPECT_TRUE(std::isnan(c.points[0].safe_rate));
  EXPECT_DOUBLE_EQ(c.points[2].win_rate, 0.5);
  EXPECT_DOUBLE_EQ(c.points[1].mean_return, 1.0);
}

TEST(Curves, BadLogsNameFileLineAndField) {
  auto err = [](const std::string& text) {
    try {
      parse_training_curve(text, "log.csv", "et", 0);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(err("iteration,env_steps,mean_return,win_rate\n1,2,3,4\n"),
            "log.csv:1: header = 'iteration,env_steps,mean_return,win_rate': missing column 'safe_rate'");
  EXPECT_EQ(err("iteration,env_steps,mean_return,win_rate,safe_rate\n1,2,3,4,5\n2,3,abc,4,5\n"),
            "log.csv:3: mean_return = 'abc': expected a number");
  EXPECT_EQ(err("iteration,env_steps,mean_return,win_rate,safe_rate\n1,2,3\n"),
            "log.csv:2: fields = '3': expected 5 fields like the header");
}

TEST(Curves, FindsLogsInATrainingFolder) {
  test::ScratchDir d_scratch("curves");
  const std::string& d = d_scratch.path;
  const std::string h = "iteration,env_steps,mean_return,win_rate,safe_rate\n";
  write_file_atomic(d + "/s2c/seed0.csv", h + "0,0,0,0.1,0.5\n1,100,1,0.3,0.7\n");
  write_file_atomic(d + "/s2c/seed1/train.csv", h + "0,0,0,0.2,0.6\n1,100,1,0.5,0.9\n");
  write_file_atomic(d + "/et/seed2.csv", h + "0,0,0,0.1,0.5\n");
  write_file_atomic(d + "/et/notes.csv", h);  // not a seed log: ignored
  auto cs = find_training_curves(d);
  ASSERT_EQ(cs.size(), 3u);
  EXPECT_EQ(cs[0].method, "et");
  EXPECT_EQ(cs[0].seed, 2);
  EXPECT_EQ(cs[1].method, "s2c");
  EXPECT_EQ(cs[1].seed, 0);
  EXPECT_EQ(cs[2].seed, 1);
  EXPECT_THROW(find_training_curves(d + "/missing"), InputError);
}

TEST(Curves, BandsAverageSeedsOnTheCommonRange) {
  TrainingCurve a{"s2c", 0, "a", {{0, 0, 0, 0.0, 0.5}, {1, 100, 0, 1.0, 0.5}}};
  TrainingCurve b{"s2c", 1, "b", {{0, 0, 0, 0.2, 0.7}, {1, 50, 0, 0.2, 0.7}, {2, 200, 0, 0.2, 0.7}}};
  TrainingCurve c{"et", 0, "c", {{0, 10, 0, 0.4, 0.4}, {1, 20, 0, 0.6, 0.4}}};
  auto bands = curve_bands({a, b, c}, 3);
  ASSERT_EQ(bands.size(), 2u);
  EXPECT_EQ(bands[0].method, "s2c");  // report order
  EXPECT_EQ(bands[0].seeds, 2);
  // Common range [0, 100]: grid 0, 50, 100.
  ASSERT_EQ(bands[0].env_steps, (std::vector<double>{0, 50, 100}));
  EXPECT_NEAR(bands[0].win_rate[1].mean, (0.5 + 0.2) / 2, 1e-12);
  EXPECT_NEAR(bands[0].win_rate[2].mean, (1.0 + 0.2) / 2, 1e-12);
  EXPECT_NEAR(bands[0].win_rate[2].std, std::sqrt(0.32), 1e-12);
  EXPECT_NEAR(bands[0].safe_rate[0].mean, 0.6, 1e-12);
  EXPECT_EQ(bands[1].method, "et");
  EXPECT_NEAR(bands[1].win_rate[1].mean, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(bands[1].win_rate[1].std, 0.0);
}
