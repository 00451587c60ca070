// The transfer table (training/eval/transfer.h): rates, Wilson intervals,
// drops from the training body, the games file round trip and its bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "backend/base/error.h"
#include "training/eval/transfer.h"

using namespace s2c;
using namespace s2c::eval;

namespace {

TransferGame g(const std::string& method, const std::string& body, int winner, bool violation,
               const std::string& cause = "contact", int seat = 0, int64_t game = 0) {
  TransferGame t;
  t.method = method;
  t.seed = 1;
  t.seat = seat;
  t.body = body;
  t.opponent = seat == 0 ? "intercept" : "goal";
  t.game = game;
  t.start_seed = 1000 + uint64_t(game);
  t.winner = winner;
  t.cause = cause;
  t.ego_violation = violation;
  t.interventions = violation ? 0 : 3;
  t.steps = 100 + game;
  return t;
}

}  // namespace

TEST(Transfer, WilsonIntervalMatchesHandComputedValues) {
  double lo = 0, hi = 0;
  // 8 of 10: centre (0.8 + 1.9208/10) / 1.38415 = 0.71673, half-width 0.22709.
  wilson95(8, 10, &lo, &hi);
  EXPECT_NEAR(lo, 0.4902, 1e-3);
  EXPECT_NEAR(hi, 0.9433, 1e-3);
  wilson95(0, 20, &lo, &hi);
  EXPECT_NEAR(lo, 0.0, 1e-12);
  EXPECT_NEAR(hi, 0.1611, 1e-3);
  wilson95(0, 0, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
}

TEST(Transfer, TableHasRatesTouchdownsAndDropsPerMethodAndBody) {
  std::vector<TransferGame> games;
  // s2c on planar: 3 wins of 4 (2 touchdowns), all safe; on go2walk: 1 win of 4 (a touchdown), one violation.
  games.push_back(g("s2c", "go2walk", 1, false, "touchdown", 0, 0));  // a transfer body first: base still first
  games.push_back(g("s2c", "go2walk", -1, true, "contact", 0, 1));
  games.push_back(g("s2c", "go2walk", 0, false, "time_out", 1, 2));
  games.push_back(g("s2c", "go2walk", -1, false, "touchdown", 1, 3));
  games.push_back(g("s2c", "planar", 1, false, "touchdown", 0, 0));
  games.push_back(g("s2c", "planar", 1, false, "touchdown", 0, 1));
  games.push_back(g("s2c", "planar", 1, false, "contact", 1, 2));
  games.push_back(g("s2c", "planar", -1, false, "touchdown", 1, 3));
  games.push_back(g("et", "planar", -1, true, "contact", 0, 0));
  games.push_back(g("et", "planar", 1, false, "touchdown", 0, 1));
  auto rows = transfer_table(games, "planar");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].method, "s2c");
  EXPECT_EQ(rows[0].body, "planar");
  EXPECT_EQ(rows[0].games, 4);
  EXPECT_DOUBLE_EQ(rows[0].wr, 0.75);
  EXPECT_DOUBLE_EQ(rows[0].sr, 1.0);
  EXPECT_EQ(rows[0].touchdowns, 2);  // the opponent's touchdown is not the ego's
  EXPECT_DOUBLE_EQ(rows[0].wr_drop, 0.0);
  EXPECT_EQ(rows[1].body, "go2walk");
  EXPECT_DOUBLE_EQ(rows[1].wr, 0.25);
  EXPECT_DOUBLE_EQ(rows[1].sr, 0.75);
  EXPECT_EQ(rows[1].touchdowns, 1);
  EXPECT_DOUBLE_EQ(rows[1].wr_drop, 0.5);
  EXPECT_DOUBLE_EQ(rows[1].sr_drop, 0.25);
  EXPECT_LT(rows[1].wr_lo, rows[1].wr);
  EXPECT_GT(rows[1].wr_hi, rows[1].wr);
  EXPECT_EQ(rows[2].method, "et");
  EXPECT_DOUBLE_EQ(rows[2].wr, 0.5);
  EXPECT_DOUBLE_EQ(rows[2].sr, 0.5);

  const std::string md = transfer_markdown(rows, "planar", 2);
  EXPECT_NE(md.find("| S2C | go2walk | 4 | 25.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| S2C | planar | 4 | 75.0 |"), std::string::npos) << md;
  const std::string csv = transfer_table_csv(rows);
  EXPECT_NE(csv.find("s2c,go2walk,4,1,0.2500,"), std::string::npos) << csv;
}

TEST(Transfer, GamesFileRoundTripsAndBadFieldsNameTheLine) {
  std::vector<TransferGame> games = {g("s2c", "planar", 1, false, "touchdown", 0, 0),
                                     g("lag+f", "go2walk", -1, true, "contact", 1, 7)};
  const std::string text = transfer_csv(games);
  EXPECT_EQ(parse_transfer(text, "t.csv"), games);
  std::string bad = text;
  bad.replace(bad.find(",ego,"), 5, ",won,");
  try {
    parse_transfer(bad, "t.csv");
    FAIL() << "a bad winner was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("winner"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("won"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_transfer("method,seed\n", "t.csv"), InputError);
  std::string seat = text;
  seat.replace(seat.find("lag+f,1,1,"), 10, "lag+f,1,2,");
  EXPECT_THROW(parse_transfer(seat, "t.csv"), InputError);
}

// Start seeds are 64-bit unsigned (the arena draws them over the whole
// range): a cached games file with a seed above 2^63 reads back. It did not
// before, and the rerun of a cached stage failed on its own file.
TEST(Transfer, StartSeedsAboveTwoToTheSixtyThirdRoundTrip) {
  std::vector<TransferGame> games = {g("s2c", "planar", 1, false, "touchdown", 0, 0)};
  games[0].start_seed = 17852240442704769818ull;
  const std::string text = transfer_csv(games);
  ASSERT_NE(text.find(",17852240442704769818,"), std::string::npos) << text;
  EXPECT_EQ(parse_transfer(text, "t.csv"), games);
  std::string neg = text;
  neg.replace(neg.find("17852240442704769818"), 20, "-1");
  EXPECT_THROW(parse_transfer(neg, "t.csv"), InputError);
  std::string big = text;
  big.replace(big.find("17852240442704769818"), 20, "18446744073709551616");  // 2^64
  EXPECT_THROW(parse_transfer(big, "t.csv"), InputError);
}

TEST(Unseen, TablePoolsSeatsPerOpponentAndAddsAnAllRowPerMethod) {
  auto u = [](const std::string& method, const std::string& opp, int winner, bool violation,
              const std::string& cause, int seat) {
    TransferGame t = g(method, "planar", winner, violation, cause, seat, 0);
    t.opponent = opp;
    return t;
  };
  std::vector<TransferGame> games = {
      // s2c vs rush: won both seats (one touchdown), safe; vs ram: lost once by its own violation, one draw.
      u("s2c", "rush", 1, false, "touchdown", 0),
      u("s2c", "rush", 1, false, "contact", 1),
      u("s2c", "ram", -1, true, "contact", 0),
      u("s2c", "ram", 0, false, "time_out", 1),
      // et only met ram: lost both.
      u("et", "ram", -1, true, "contact", 0),
      u("et", "ram", -1, false, "touchdown", 1),
  };
  auto rows = unseen_table(games);
  ASSERT_EQ(rows.size(), 5u);  // s2c: rush, ram, all; et: ram, all
  EXPECT_EQ(rows[0].method, "s2c");
  EXPECT_EQ(rows[0].opponent, "rush");
  EXPECT_EQ(rows[0].games, 2);
  EXPECT_DOUBLE_EQ(rows[0].wr, 1.0);
  EXPECT_EQ(rows[0].touchdowns, 1);
  EXPECT_DOUBLE_EQ(rows[0].sr, 1.0);
  EXPECT_EQ(rows[1].opponent, "ram");
  EXPECT_DOUBLE_EQ(rows[1].wr, 0.0);
  EXPECT_DOUBLE_EQ(rows[1].lr, 0.5);
  EXPECT_DOUBLE_EQ(rows[1].sr, 0.5);
  EXPECT_EQ(rows[2].opponent, "all");
  EXPECT_EQ(rows[2].games, 4);
  EXPECT_EQ(rows[2].wins, 2);
  EXPECT_EQ(rows[2].losses, 1);
  EXPECT_DOUBLE_EQ(rows[2].sr, 0.75);
  double lo = 0, hi = 0;
  wilson95(2, 4, &lo, &hi);
  EXPECT_DOUBLE_EQ(rows[2].wr_lo, lo);
  EXPECT_DOUBLE_EQ(rows[2].wr_hi, hi);
  EXPECT_EQ(rows[3].method, "et");
  EXPECT_EQ(rows[3].opponent, "ram");
  EXPECT_EQ(rows[4].opponent, "all");
  EXPECT_DOUBLE_EQ(rows[4].lr, 1.0);
  EXPECT_EQ(rows[4].touchdowns, 0);  // a loss by the opponent's touchdown is not the ego's

  const std::string md = unseen_markdown(rows, 1);
  EXPECT_NE(md.find("| S2C | rush | 2 | 100.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| ET | **all** | 2 | **0.0** |"), std::string::npos) << md;
  const std::string csv = unseen_table_csv(rows);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "method,opponent,games,wins,losses,wr,wr_lo,wr_hi,lr,sr,touchdowns");
  EXPECT_NE(csv.find("\ns2c,all,4,2,1,0.5000,"), std::string::npos) << csv;
}
