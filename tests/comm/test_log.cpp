// LCM event logs: write/read round trip, atomic naming, bus recording, bad files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/comm/log.h"
#include "tests/comm/sample_messages.h"

using namespace s2c;
using namespace s2c::comm;
using namespace s2c::comm::testing;

namespace {
std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("s2c_log_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace

TEST(Log, WriteThenReadGivesTheSameEvents) {
  auto d = temp_dir("roundtrip");
  std::string path = (d / "rounds" / "round_0001.lcmlog").string();
  auto ts = sample_trial_state();
  auto rs = sample_robot_state();
  auto ev = sample_round_event();
  {
    LogWriter w(path);
    w.write(channel::kTrialState, 1000, ts);
    w.write(channel::kRobotState, 2000, rs);
    w.write(channel::kRoundEvent, 3000, ev);
    const uint8_t odd[5] = {9, 8, 7, 6, 5};
    w.write("OPAQUE", 4000, odd, sizeof odd);
    EXPECT_EQ(w.events(), 4);
    w.close();
    EXPECT_FALSE(w.is_open());
  }
  LogReader r(path);
  auto all = r.read_all();
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].channel, channel::kTrialState);
  EXPECT_EQ(all[0].utime, 1000);
  EXPECT_EQ(all[0].data, encode(ts));
  EXPECT_EQ(all[1].channel, channel::kRobotState);
  EXPECT_EQ(all[1].utime, 2000);
  EXPECT_EQ(all[2].utime, 3000);
  EXPECT_EQ(all[3].channel, "OPAQUE");
  EXPECT_EQ(all[3].data, (std::vector<uint8_t>{9, 8, 7, 6, 5}));
  EXPECT_LT(all[0].eventnum, all[3].eventnum);

  s2c_lcm::trial_state_t back{};
  ASSERT_EQ(all[0].decode_as(back), DecodeStatus::ok);
  EXPECT_EQ(back.method, "s2c");
  EXPECT_EQ(back.joint_position, ts.joint_position);
  s2c_lcm::trial_state_t wrong{};
  EXPECT_EQ(all[1].decode_as(wrong), DecodeStatus::wrong_type);
  EXPECT_FALSE(r.next().has_value());
  std::filesystem::remove_all(d);
}

TEST(Log, FinalNameAppearsOnlyWhenClosed) {
  auto d = temp_dir("partial");
  std::string path = (d / "r.lcmlog").string();
  {
    LogWriter w(path);
    w.write(channel::kTrackerPose, 1, sample_tracker_pose());
    EXPECT_TRUE(std::filesystem::exists(w.partial_path()));
    EXPECT_FALSE(std::filesystem::exists(path));
  }  // the destructor closes
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  EXPECT_EQ(LogReader(path).read_all().size(), 1u);
  std::filesystem::remove_all(d);
}

TEST(Log, RecordsWhatTheBusHears) {
  auto d = temp_dir("record");
  std::string path = (d / "r.lcmlog").string();
  Bus bus("memq://");
  LogWriter w(path);
  auto id = w.record_from(bus);
  bus.publish(channel::kTrialState, sample_trial_state());
  bus.publish(channel::kRobotCmd, sample_robot_cmd());
  bus.publish(channel::kOperatorCmd, sample_operator_cmd());
  EXPECT_EQ(bus.drain(), 3);
  bus.unsubscribe(id);
  bus.publish(channel::kRobotCmd, sample_robot_cmd());  // after unsubscribing: not logged
  bus.drain();
  w.close();
  auto all = LogReader(path).read_all();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].channel, channel::kTrialState);
  EXPECT_EQ(all[1].channel, channel::kRobotCmd);
  EXPECT_EQ(all[2].channel, channel::kOperatorCmd);
  EXPECT_GT(all[0].utime, 0);  // LCM receive time
  s2c_lcm::robot_cmd_t c{};
  EXPECT_EQ(all[1].decode_as(c), DecodeStatus::ok);
  EXPECT_FLOAT_EQ(c.kp[3], 40.0f);
  std::filesystem::remove_all(d);
}

TEST(Log, TruncatedLogKeepsTheCompleteEvents) {
  auto d = temp_dir("trunc");
  std::string path = (d / "r.lcmlog").string();
  {
    LogWriter w(path);
    for (int i = 0; i < 3; ++i) w.write(channel::kRobotState, i, sample_robot_state());
  }
  auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 10);
  auto all = LogReader(path).read_all();
  EXPECT_EQ(all.size(), 2u);
  std::filesystem::remove_all(d);
}

TEST(Log, BadFilesAreInputErrors) {
  auto d = temp_dir("bad");
  EXPECT_THROW(LogReader((d / "missing.lcmlog").string()), InputError);
  {
    std::ofstream f(d / "text.lcmlog");
    f << "this is not an LCM log\n";
  }
  try {
    LogReader r((d / "text.lcmlog").string());
    ADD_FAILURE() << "accepted a text file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("text.lcmlog"), std::string::npos) << e.what();
  }
  { std::ofstream f(d / "empty.lcmlog"); }
  EXPECT_TRUE(LogReader((d / "empty.lcmlog").string()).read_all().empty());
  std::filesystem::remove_all(d);
}
