// Game records: CSV round trip, validation errors with file and line, merge by key.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "synthetic.h"
#include "training/eval/games.h"

using namespace s2c;
using namespace s2c::eval;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_games(text, "g.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader =
    "row_method,row_seed,col_method,col_seed,row_seat,episode,start_seed,winner,cause,fault,row_violation,"
    "col_violation,row_interventions,col_interventions,steps\n";

}  // namespace

TEST(Games, HeaderIsExactlyTheDocumentedColumns) {
  std::string h;
  for (const auto& c : games_header()) h += (h.empty() ? "" : ",") + c;
  EXPECT_EQ(h + "\n", kHeader);
}

TEST(Games, WriteReadRoundTrip) {
  auto games = test::synthetic_games(test::paper_like_methods(), 2, 2, true, 3);
  ASSERT_GT(games.size(), 100u);
  test::ScratchDir dir_scratch("roundtrip");
  const std::string& dir = dir_scratch.path;
  write_games(dir + "/games.csv", games);
  auto back = read_games(dir + "/games.csv");
  EXPECT_EQ(back, games);
  // Fields as documented.
  GameRecord g;
  g.row = {"et+f", 2};
  g.col = {"s2c", 0};
  g.row_seat = 1;
  g.episode = 7;
  g.start_seed = 18446744073709551615ull;
  g.winner = Side::col;
  g.cause = "contact";
  g.fault = Side::row;
  g.row_violation = true;
  g.row_interventions = 12;
  g.steps = 311;
  EXPECT_EQ(games_csv({g}), kHeader + "et+f,2,s2c,0,1,7,18446744073709551615,col,contact,row,1,0,12,0,311\n");
  EXPECT_EQ(parse_games(games_csv({g}), "x")[0], g);
  // A draw has an empty fault; CRLF line ends are accepted.
  auto d = parse_games(kHeader + "s2c,0,et,1,0,0,5,draw,time_out,,0,0,3,0,500\r\n", "x");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].winner, Side::none);
  EXPECT_EQ(d[0].fault, Side::none);
  EXPECT_EQ(player_label(g.row), "ET\u2020/s2");
}

TEST(Games, MalformedFilesNameFileLineFieldAndValue) {
  const std::string ok = "s2c,0,et,1,0,0,5,row,touchdown,,0,0,3,0,200\n";
  EXPECT_EQ(error_of(kHeader + ok + ok + "s2c,0,et,1,0,2,5,maybe,touchdown,,0,0,3,0,200\n"),
            "g.csv:4: winner = 'maybe': expected row|col|draw");
  EXPECT_EQ(error_of(kHeader + ok + "s2c,0,et,1,0,1,5,row,touchdown,,0,0,3,0\n"),
            "g.csv:3: fields = '14': expected 15 comma-separated fields");
  EXPECT_EQ(error_of(kHeader + "s2c,0,et,1,2,0,5,row,touchdown,,0,0,3,0,200\n"),
            "g.csv:2: row_seat = '2': expected 0 or 1");
  EXPECT_EQ(error_of(kHeader + "s2c,x,et,1,0,0,5,row,touchdown,,0,0,3,0,200\n"),
            "g.csv:2: row_seed = 'x': expected a seed (integer >= 0)");
  EXPECT_EQ(error_of(kHeader + "s2c,0,et,1,0,0,5,row,teleport,,0,0,3,0,200\n"),
            "g.csv:2: cause = 'teleport': expected touchdown|contact|fell|out_of_bounds|time_out|draw");
  EXPECT_EQ(error_of(kHeader + "s2c,0,et,1,0,0,5,row,touchdown,,0,2,3,0,200\n"),
            "g.csv:2: col_violation = '2': expected 0 or 1");
  EXPECT_EQ(error_of(kHeader + "s2c,0,et,1,0,0,5,row,touchdown,,0,0,-3,0,200\n"),
            "g.csv:2: row_interventions = '-3': expected a count (integer >= 0)");
  // The rules: the player at fault loses, and had a violation.
  EXPECT_EQ(error_of(kHeader + "s2c,0,et,1,0,0,5,row,contact,row,1,0,3,0,200\n"),
            "g.csv:2: winner = 'row': expected col (fault = row loses the game)");
  EXPECT_EQ(error_of(kHeader + "s2c,0,et,1,0,0,5,row,contact,col,0,0,3,0,200\n"),
            "g.csv:2: col_violation = '0': expected 1 (fault = col needs a violation)");
  // Blank lines are skipped but still counted.
  EXPECT_EQ(error_of(kHeader + ok + "\n" + "s2c,0,et,1,0,2,5,row,touchdown,bad,0,0,3,0,200\n"),
            "g.csv:4: fault = 'bad': expected row, col or empty");
  EXPECT_NE(error_of("winner,row\n1,2\n").find("g.csv:1: header = 'winner,row': expected the columns row_method,"),
            std::string::npos);
  EXPECT_EQ(error_of(""), "g.csv:1: header = '': empty file; expected the games.csv header");
  // A file on disk: the message names the path.
  test::ScratchDir dir_scratch("bad");
  const std::string& dir = dir_scratch.path;
  write_file_atomic(dir + "/games.csv", kHeader + ok + "s2c,0,et,1,0,1,5,row,touchdown,,0,0,3,0,abc\n");
  try {
    read_games(dir + "/games.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir + "/games.csv:3: steps = 'abc': expected a step count (integer >= 0)");
  }
  EXPECT_THROW(read_games(dir + "/missing.csv"), InputError);
}

TEST(Games, MergeByKeyIsOrderIndependentAndDeduplicates) {
  auto games = test::synthetic_games(test::paper_like_methods(), 2, 3, true, 11);
  // Split into three "worker" files by a pseudo-random rule, with overlap.
  std::vector<GameSource> parts(3);
  for (size_t i = 0; i < games.size(); ++i) {
    parts[(i * 7919) % 3].games.push_back(games[i]);
    if (i % 10 == 0) parts[(i + 1) % 3].games.push_back(games[i]);  // re-run job: identical record
  }
  for (int k = 0; k < 3; ++k) parts[k].name = "part" + std::to_string(k) + ".csv";
  for (auto& p : parts) std::reverse(p.games.begin(), p.games.end());
  auto sorted = games;
  std::sort(sorted.begin(), sorted.end(), [](const GameRecord& a, const GameRecord& b) { return a.key() < b.key(); });
  auto m1 = merge_games(parts);
  std::reverse(parts.begin(), parts.end());
  auto m2 = merge_games(parts);
  std::rotate(parts.begin(), parts.begin() + 1, parts.end());
  auto m3 = merge_games(parts);
  EXPECT_EQ(m1, sorted);
  EXPECT_EQ(m2, sorted);
  EXPECT_EQ(m3, sorted);

  // Same key, different outcome: an error naming both sources (in a fixed order).
  GameSource a{"b.csv", {games[0]}}, b{"a.csv", {games[0]}};
  b.games[0].steps += 1;
  std::string e1, e2;
  try {
    merge_games({a, b});
  } catch (const InputError& e) {
    e1 = e.what();
  }
  try {
    merge_games({b, a});
  } catch (const InputError& e) {
    e2 = e.what();
  }
  EXPECT_NE(e1.find("a.csv and b.csv"), std::string::npos) << e1;
  EXPECT_NE(e1.find("different outcomes"), std::string::npos) << e1;
  EXPECT_EQ(e1, e2);

  // From files.
  test::ScratchDir dir_scratch("merge");
  const std::string& dir = dir_scratch.path;
  write_games(dir + "/w0.csv", parts[0].games);
  write_games(dir + "/w1.csv", parts[1].games);
  write_games(dir + "/w2.csv", parts[2].games);
  EXPECT_EQ(read_and_merge_games({dir + "/w2.csv", dir + "/w0.csv", dir + "/w1.csv"}), sorted);
}

TEST(Games, MethodNamesAndOrder) {
  EXPECT_EQ(method_display("s2c"), "S2C");
  EXPECT_EQ(method_display("nom+f"), "Nom\u2020");
  EXPECT_EQ(method_display("zeta"), "zeta");
  EXPECT_TRUE(is_filtered_variant("lag+f"));
  EXPECT_FALSE(is_filtered_variant("lag"));
  EXPECT_EQ(base_method("cpo+f"), "cpo");
  EXPECT_EQ(order_methods({"lag+f", "zeta", "cpo", "s2c", "et+f", "et", "lag", "nom", "cpo", "alpha"}),
            (std::vector<std::string>{"s2c", "et", "nom", "cpo", "lag", "et+f", "lag+f", "alpha", "zeta"}));
}
