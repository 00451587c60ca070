// `s2c trials export-log` end to end: the built executable on stores made
// here (bad input exits 2 with one line, nothing overwritten without --force,
// a session's rounds into a folder, the LCM copy), and (suite McapReference,
// ctest `mcap_reference_reader`, after the `mcap_npm_install` fixture) a
// real round of the console on memq:// exported and read back by the
// reference MCAP reader (@mcap/core via tests/trial/mcap_read.mjs), compared
// with the LCM log as LogReader reads it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "backend/base/fileio.h"
#include "backend/comm/json.h"
#include "backend/comm/log.h"
#include "backend/comm/mcap.h"
#include "backend/comm/messages.h"
#include "backend/trial/store.h"
#include "tests/app/cli.h"
#include "tests/comm/sample_messages.h"
#include "tests/trial/trial_fixtures.h"

#if !defined(S2C_EXE) || !defined(S2C_NODE) || !defined(S2C_NPM_MCAP)
#error "S2C_EXE, S2C_NODE and S2C_NPM_MCAP must name s2c, node and the npm prefix holding @mcap/core"
#endif

using namespace s2c;
using namespace s2c::trial;
using namespace s2c::trial::testing;

namespace {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A store of three rounds (trial_fixtures.h); rounds 2 and 3 get LCM logs of
// sample messages, round 1 keeps a log path that does not exist.
struct Store {
  std::filesystem::path dir = temp_dir();
  std::string path = (dir / "trials.db").string();
  int64_t session = 0, r1 = 0, r2 = 0, r3 = 0;
  Store() {
    TrialStore s(path);
    session = add_session(s);
    r1 = add_round(s, session, {});
    r2 = add_round(s, session, {"et", "defender", "human", "touchdown", "", true, 1.5, 3.0});
    r3 = add_round(s, session, {});
    for (int64_t r : {r2, r3}) {
      const std::string log = (dir / ("round_" + std::to_string(r) + ".lcmlog")).string();
      comm::LogWriter w(log);
      w.write(comm::channel::kTrialState, 1'700'000'000'200'000 + r, comm::testing::sample_trial_state());
      w.write(comm::channel::kRobotCmd, 1'700'000'000'300'000, comm::testing::sample_robot_cmd());
      const uint8_t odd[3] = {1, 2, 3};
      w.write("OPAQUE", 1'700'000'000'400'000, odd, sizeof odd);
      w.close();
      s.set_log_path(r, log);
    }
  }
  std::string store() const { return "trials --store " + quote(path) + " export-log "; }
};

}  // namespace

TEST(TrialsMcap, OneRoundToAFileAndNeverOverAnExistingOne) {
  Store st;
  const std::string out = (st.dir / "out" / "r3.mcap").string();
  test::Run r = test::run(st.store() + "--round " + std::to_string(st.r3) + " --format mcap --out " + quote(out));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("2 of 3 events"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of no s2c type"), std::string::npos) << "the skipped event is reported: " << r.out;
  const std::string bytes = read_file(out);
  ASSERT_GT(bytes.size(), 16u);
  EXPECT_EQ(bytes.substr(0, 8), std::string(comm::kMcapMagic));
  EXPECT_EQ(bytes.substr(bytes.size() - 8), std::string(comm::kMcapMagic));
  for (const char* s : {"s2c.field", "s2c.round", "s2c.export", "effective_winner", "trial_state_t", "TRIAL_STATE"})
    EXPECT_NE(bytes.find(s), std::string::npos) << s;
  // The fixture's session config ("control_hz: 50") is no s2c config: the
  // field says so instead of guessing.
  EXPECT_NE(bytes.find("unknown: the session's stored config does not load"), std::string::npos);

  // Again: refused, the file untouched; --force replaces it; round 0 is the last.
  test::Run again = test::run(st.store() + "--round " + std::to_string(st.r3) + " --out " + quote(out));
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_NE(again.out.find("exists (--force replaces it)"), std::string::npos) << again.out;
  EXPECT_EQ(test::lines(again.out), 1) << again.out;
  EXPECT_EQ(read_file(out), bytes);
  test::Run forced = test::run(st.store() + "--round 0 --out " + quote(out) + " --force");
  ASSERT_EQ(forced.code, 0) << forced.out;
  EXPECT_NE(forced.out.find("round " + std::to_string(st.r3)), std::string::npos) << forced.out;
  for (const auto& e : std::filesystem::directory_iterator(st.dir / "out"))
    EXPECT_EQ(e.path().filename(), "r3.mcap") << "no temporary file left";
}

TEST(TrialsMcap, BadInputExitsTwoWithOneLine) {
  Store st;
  const std::string out = quote((st.dir / "x.mcap").string());
  const std::string dir = quote((st.dir / "d").string());
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"--out " + out, "give one of --round N, --session S or --all"},
      {"--round 2 --all --out-dir " + dir, "give one of"},
      {"--round 2 --format xlsx --out " + out, "format = 'xlsx'"},
      {"--round 999 --out " + out, "round = '999'"},
      {"--round " + std::to_string(st.r1) + " --out " + out, "round_" + std::to_string(st.r1) + ".lcmlog"},
      {"--round 2", "give either --out FILE or --out-dir DIR"},
      {"--round 2 --out " + out + " --out-dir " + dir, "give either --out FILE or --out-dir DIR"},
      {"--session " + std::to_string(st.session) + " --out " + out, "give --out-dir"},
      {"--session 12345 --out-dir " + dir, "session = '12345'"},
  };
  for (const auto& c : cases) {
    test::Run r = test::run(st.store() + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(test::lines(r.out), 1) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(st.dir / "x.mcap"));
  EXPECT_FALSE(std::filesystem::exists(st.dir / "d"));
}

TEST(TrialsMcap, ASessionIntoAFolderAndTheLcmCopy) {
  Store st;
  const auto dir = st.dir / "session";
  test::Run r = test::run(st.store() + "--session " + std::to_string(st.session) + " --out-dir " + quote(dir.string()));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("round " + std::to_string(st.r1) + " skipped: cannot open"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 round(s) exported"), std::string::npos) << r.out;
  for (int64_t id : {st.r2, st.r3})
    EXPECT_TRUE(std::filesystem::exists(dir / ("round_" + std::to_string(id) + ".mcap"))) << id;
  EXPECT_FALSE(std::filesystem::exists(dir / ("round_" + std::to_string(st.r1) + ".mcap")));

  // One existing target refuses the whole batch before anything is written.
  const auto lcm = st.dir / "lcm";
  std::filesystem::create_directories(lcm);
  const auto taken = lcm / ("round_" + std::to_string(st.r3) + ".lcmlog");
  { std::ofstream(taken) << "mine\n"; }
  test::Run refused = test::run(st.store() + "--all --format lcm --out-dir " + quote(lcm.string()));
  EXPECT_EQ(refused.code, 2) << refused.out;
  EXPECT_FALSE(std::filesystem::exists(lcm / ("round_" + std::to_string(st.r2) + ".lcmlog")));
  EXPECT_EQ(read_file(taken.string()), "mine\n");
  test::Run copied = test::run(st.store() + "--all --format lcm --force --out-dir " + quote(lcm.string()));
  ASSERT_EQ(copied.code, 0) << copied.out;
  TrialStore s(st.path, StoreMode::tool);
  EXPECT_EQ(read_file(taken.string()), read_file(s.round(st.r3)->log_path));
}

// ---- the reference reader ---------------------------------------------------

TEST(McapReference, AConsoleRoundReadsBackThroughTheReferenceReader) {
  const auto dir = temp_dir();
  const std::string store = (dir / "trials.db").string();
  // A short asymmetric round of the planar twin, as the console tests play it.
  test::Run con =
      test::run("console --twin --lcm memq:// --store " + quote(store) +
                " --duration 4 --auto attacker:goal --set console.robot=planar --set game.variant=asymmetric"
                " --set game.episode_s=1.0 --set console.countdown_s=0.1 --set console.finished_hold_s=0.1"
                " --set twin.human_strategy=intercept");
  ASSERT_EQ(con.code, 0) << con.out;
  RoundRecord round;
  {
    TrialStore s(store, StoreMode::tool);
    for (const auto& r : s.rounds())
      if (r.state == RoundState::finished && !r.log_path.empty() && std::filesystem::exists(r.log_path)) {
        round = r;
        break;
      }
  }
  ASSERT_GT(round.id, 0) << "no finished round with a log:\n" << con.out;

  const std::string mcap = (dir / "round.mcap").string();
  test::Run ex = test::run("trials --store " + quote(store) + " export-log --round " + std::to_string(round.id) +
                           " --format mcap --out " + quote(mcap));
  ASSERT_EQ(ex.code, 0) << ex.out;
  const std::string summary = (dir / "summary.json").string(), err = (dir / "node.err").string();
  const int rc =
      std::system((quote(S2C_NODE) + " " + quote(std::string(S2C_SOURCE_DIR) + "/tests/trial/mcap_read.mjs") + " " +
                   quote(S2C_NPM_MCAP) + " " + quote(mcap) + " >" + quote(summary) + " 2>" + quote(err))
                      .c_str());
  ASSERT_EQ(rc, 0) << "node " << S2C_NODE << " on " << mcap << ":\n" << read_file(err);
  const auto j = nlohmann::json::parse(read_file(summary));

  // The LCM log as LogReader reads it: what the MCAP must hold.
  comm::LogReader in(round.log_path);
  std::vector<comm::LogEvent> events = in.read_all();
  ASSERT_GT(events.size(), 50u);
  std::map<std::string, int64_t> counts;
  std::map<std::string, std::vector<std::string>> payloads;  // per channel, in log order
  std::set<std::string> types;
  std::vector<std::pair<std::string, std::string>> times;  // (channel, log time ns) in log order
  for (const auto& e : events) {
    const std::string type = comm::channel_type(e.channel);
    ASSERT_FALSE(type.empty()) << e.channel;
    types.insert(type);
    ++counts[e.channel];
    payloads[e.channel].push_back(comm::json_line(comm::to_json(e.data.data(), e.data.size(), type)));
    times.emplace_back(e.channel, std::to_string(e.utime * 1000));
  }
  EXPECT_GE(counts.size(), 5u) << "TRIAL_STATE, ROUND_EVENT, ROBOT_STATE, ROBOT_CMD, TRACKER_POSE at least";

  for (const char* reader : {"stream", "indexed"}) {
    SCOPED_TRACE(reader);
    const auto& r = j[reader];
    EXPECT_EQ(r["header"]["library"], std::string("s2c ") + S2C_VERSION);
    EXPECT_EQ(r["header"]["profile"], "");
    using Counts = std::map<std::string, int64_t>;
    EXPECT_EQ(r["counts"].get<Counts>(), counts);
    EXPECT_TRUE(r["all_parse"].get<bool>());
    std::set<std::string> topics, schema_names;
    for (const auto& c : r["channels"]) {
      topics.insert(c["topic"]);
      EXPECT_EQ(c["message_encoding"], "json");
    }
    for (const auto& s : r["schemas"]) {
      schema_names.insert(s["name"]);
      EXPECT_EQ(s["encoding"], "jsonschema");
      EXPECT_TRUE(s["parses"].get<bool>()) << s["name"];
      EXPECT_EQ(s["data"], comm::json_line(comm::json_schema(s["name"]))) << s["name"];
    }
    std::set<std::string> channels;
    for (const auto& [c, n] : counts) channels.insert(c);
    EXPECT_EQ(topics, channels);
    EXPECT_EQ(schema_names, types);
    // Payloads: the first few per channel (stream order is log order; the
    // indexed reader's, time order, gives some of the same channel's).
    for (const auto& [topic, got] : r["payloads"].items())
      for (size_t k = 0; k < got.size(); ++k) {
        const auto& want = payloads.at(topic);
        if (std::string(reader) == "stream")
          EXPECT_EQ(got[k], want.at(k)) << topic << " #" << k;
        else
          EXPECT_NE(std::find(want.begin(), want.end(), got[k].get<std::string>()), want.end()) << topic;
      }
    // Field and round metadata.
    const auto& field = r["metadata"]["s2c.field"];
    EXPECT_EQ(field["variant"], "asymmetric");
    EXPECT_EQ(field["robot"], "planar");
    EXPECT_EQ(field["field_length_m"], "5.2");
    EXPECT_EQ(field["field_width_m"], "3");
    EXPECT_EQ(field["player0_goal_x_m"], "1.9");
    EXPECT_EQ(field["player0_end_zone_x_m"], "1.9,2.8");
    EXPECT_EQ(field["player0_role"], "attacker");
    const auto& rm = r["metadata"]["s2c.round"];
    EXPECT_EQ(rm["round"], std::to_string(round.id));
    EXPECT_EQ(rm["session"], std::to_string(round.session));
    EXPECT_EQ(rm["method"], "goal");
    EXPECT_EQ(rm["winner"], round.winner);
    EXPECT_EQ(rm["log"], round.log_path);
    EXPECT_EQ(r["metadata"]["s2c.export"]["messages"], std::to_string(events.size()));
  }
  // Log times: the stream in log order, the indexed reader in time order.
  std::vector<std::pair<std::string, std::string>> stream_times, indexed_times;
  for (const auto& m : j["stream"]["messages"]) stream_times.emplace_back(m[0], m[1]);
  for (const auto& m : j["indexed"]["messages"]) indexed_times.emplace_back(m[0], m[1]);
  EXPECT_EQ(stream_times, times);
  // Decimal u64 strings: the shorter is the smaller.
  auto earlier = [](const std::string& a, const std::string& b) {
    return std::make_pair(a.size(), a) < std::make_pair(b.size(), b);
  };
  auto by_time = [&](const auto& a, const auto& b) {
    return earlier(a.second, b.second) || (a.second == b.second && a.first < b.first);
  };
  for (size_t i = 1; i < indexed_times.size(); ++i)
    EXPECT_FALSE(earlier(indexed_times[i].second, indexed_times[i - 1].second)) << "out of time order at " << i;
  std::sort(times.begin(), times.end(), by_time);
  std::sort(indexed_times.begin(), indexed_times.end(), by_time);
  EXPECT_EQ(indexed_times, times);

  const auto& st = j["indexed"]["statistics"];
  EXPECT_EQ(st["message_count"], std::to_string(events.size()));
  EXPECT_EQ(st["schema_count"], types.size());
  EXPECT_EQ(st["channel_count"], counts.size());
  EXPECT_EQ(st["metadata_count"], 3);
  EXPECT_GE(st["chunk_count"].get<int>(), 1);
  EXPECT_EQ(j["indexed"]["chunk_indexes"], st["chunk_count"]);
  EXPECT_EQ(j["indexed"]["metadata_indexes"], 3);
  for (const auto& [c, n] : counts) EXPECT_EQ(st["channel_message_counts"][c], std::to_string(n)) << c;
  EXPECT_TRUE(j["stream"]["done"].get<bool>());
  EXPECT_EQ(j["stream"]["records"]["Footer"], 1);
  EXPECT_EQ(j["stream"]["records"]["DataEnd"], 1);
  EXPECT_TRUE(j["indexed"]["data_section_crc_ok"].get<bool>());
}
