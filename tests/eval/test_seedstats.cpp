// Seed-level statistics: the sign-flip test on cases enumerated by hand, the
// paired comparison by seed, the decision rules, the cluster bootstrap over
// seeds (wider than the game-level interval when one seed of three is bad;
// width 0 with one seed; seeded and thread-independent), and the report's
// headline, sections and CSVs built from them.
#include <gtest/gtest.h>

#include <cmath>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "synthetic.h"
#include "training/eval/elo.h"
#include "training/eval/report.h"
#include "training/eval/seedstats.h"

using namespace s2c;
using namespace s2c::eval;

namespace {

// Deterministic games: every pair (i < j) plays n games per seat; the row
// player wins round(n · P(i beats j)) of them (Bradley–Terry on `strength`,
// Elo scale), the rest are losses. Players with `violates` have a
// violation (that decides nothing) in every game.
struct Spec {
  Player p;
  double strength;
  bool violates = false;
};
std::vector<GameRecord> det_games(const std::vector<Spec>& pool, int n) {
  std::vector<GameRecord> out;
  for (size_t i = 0; i < pool.size(); ++i)
    for (size_t j = i + 1; j < pool.size(); ++j)
      for (int seat = 0; seat < 2; ++seat) {
        const double p = 1 / (1 + std::pow(10.0, (pool[j].strength - pool[i].strength) / 400));
        const int w = int(std::lround(n * p));
        for (int e = 0; e < n; ++e) {
          GameRecord g;
          g.row = pool[i].p;
          g.col = pool[j].p;
          g.row_seat = seat;
          g.episode = e;
          g.winner = e < w ? Side::row : Side::col;
          g.cause = "touchdown";
          g.row_violation = pool[i].violates;
          g.col_violation = pool[j].violates;
          g.steps = 10;
          out.push_back(g);
        }
      }
  return out;
}

BootstrapOptions boot(int r, uint64_t seed = 1, int threads = 0) {
  BootstrapOptions b;
  b.replicates = r;
  b.seed = seed;
  b.threads = threads;
  return b;
}

double width(const Interval& i) { return i.hi - i.lo; }

}  // namespace

TEST(SeedStats, SignFlipPValuesMatchTheEnumeration) {
  // {1, 2, 3}: of the 8 sign assignments only + + + reaches the observed 6.
  EXPECT_DOUBLE_EQ(sign_flip_p({1, 2, 3}), 1.0 / 8);
  // {1, -2, 3}, observed 2: the sums are 6, 4, 2, 0, 0, -2, -4, -6; three are >= 2.
  EXPECT_DOUBLE_EQ(sign_flip_p({1, -2, 3}), 3.0 / 8);
  // One seed: p is 1/2 at best.
  EXPECT_DOUBLE_EQ(sign_flip_p({0.5}), 0.5);
  EXPECT_DOUBLE_EQ(sign_flip_p({-1}), 1.0);
  EXPECT_DOUBLE_EQ(sign_flip_p({0, 0}), 1.0);
  EXPECT_TRUE(std::isnan(sign_flip_p({})));
  // Five positive seeds: 1/32 < 0.05.
  EXPECT_DOUBLE_EQ(sign_flip_p({1, 1, 1, 1, 1}), 1.0 / 32);
  // Above 20 seeds, Monte Carlo: 21 equal positive differences have exact p
  // 2^-21, so (1 + k) / (1 + samples) is 1 / 1001 unless a draw hit + ... +.
  const double p = sign_flip_p(std::vector<double>(21, 1.0), 4, 1000);
  EXPECT_LE(p, 2.0 / 1001);
  EXPECT_GE(p, 1.0 / 1001);
  EXPECT_EQ(p, sign_flip_p(std::vector<double>(21, 1.0), 4, 1000));  // seeded
}

TEST(SeedStats, PairedBySeedUsesTheSeedsBothMethodsHave) {
  // Players: a/0..2 and b/0..3 (b/3 has no partner); one game each, only so
  // that they are in the table.
  std::vector<GameRecord> g;
  std::vector<Player> ps = {{"a", 0}, {"a", 1}, {"a", 2}, {"b", 0}, {"b", 1}, {"b", 2}, {"b", 3}};
  for (size_t i = 0; i + 1 < ps.size(); ++i) {
    GameRecord r;
    r.row = ps[i];
    r.col = ps[i + 1];
    r.winner = Side::row;
    r.cause = "touchdown";
    g.push_back(r);
  }
  auto t = build_pair_table(g);
  ASSERT_EQ(t.size(), 7);
  // t.players is sorted: a0 a1 a2 b0 b1 b2 b3.
  auto c = paired_by_seed(t, {3, 4, 5, 1, 2, 3, 100}, "a", "b", boot(200));
  EXPECT_EQ(c.seeds, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(c.diff, (std::vector<double>{2, 2, 2}));
  EXPECT_DOUBLE_EQ(c.mean, 2);
  EXPECT_DOUBLE_EQ(c.ci.lo, 2);
  EXPECT_DOUBLE_EQ(c.ci.hi, 2);
  EXPECT_DOUBLE_EQ(c.p, 1.0 / 8);
  // The other way round: every assignment is >= -6.
  auto d = paired_by_seed(t, {3, 4, 5, 1, 2, 3, 100}, "b", "a", boot(200));
  EXPECT_DOUBLE_EQ(d.mean, -2);
  EXPECT_DOUBLE_EQ(d.p, 1.0);
  // A difference that varies by seed: {1, -2, 3} -> 3/8, interval inside [-2, 3].
  auto e = paired_by_seed(t, {2, 0, 4, 1, 2, 1, 0}, "a", "b", boot(500));
  EXPECT_DOUBLE_EQ(e.p, 3.0 / 8);
  EXPECT_NEAR(e.mean, 2.0 / 3, 1e-12);
  EXPECT_GE(e.ci.lo, -2);
  EXPECT_LE(e.ci.hi, 3);
  EXPECT_LT(e.ci.lo, e.ci.hi);
}

TEST(SeedStats, DecisionRules) {
  EXPECT_EQ(decide_above({1, 2}, 0.01, 0.95, 5), Verdict::holds);
  EXPECT_EQ(decide_above({1, 2}, 0.10, 0.95, 5), Verdict::undecided);  // the test does not agree
  EXPECT_EQ(decide_above({-1, 2}, 0.01, 0.95, 5), Verdict::undecided);
  EXPECT_EQ(decide_above({-2, -1}, 0.99, 0.95, 5), Verdict::fails);
  EXPECT_EQ(decide_above({1, 2}, 0.0, 0.95, 1), Verdict::undecided);  // one seed
  EXPECT_EQ(decide_above({}, 0.0, 0.95, 5), Verdict::undecided);
  EXPECT_EQ(decide_below({0.01, 0.05}, 0.074, 3), Verdict::holds);
  EXPECT_EQ(decide_below({0.08, 0.10}, 0.074, 3), Verdict::fails);
  EXPECT_EQ(decide_below({0.05, 0.10}, 0.074, 3), Verdict::undecided);
  EXPECT_EQ(decide_below({0.01, 0.05}, 0.074, 1), Verdict::undecided);
  EXPECT_STREQ(verdict_name(Verdict::fails), "does not hold");
  // Differences of replicates: {1, 2, 2}; type-7 quantiles 1.05 and 2.
  auto i = difference_interval({{1, 0}, {2, 0}, {3, 1}}, 0, 1, 0.95);
  EXPECT_NEAR(i.lo, 1.05, 1e-12);
  EXPECT_NEAR(i.hi, 2.0, 1e-12);
}

TEST(SeedStats, ClusterIntervalIsWiderThanTheGameLevelOneWhenOneSeedIsBad) {
  // Method a: two strong seeds and one bad one; b and c: three equal seeds.
  std::vector<Spec> pool = {{{"a", 0}, 300}, {{"a", 1}, 300}, {{"a", 2}, -300}, {{"b", 0}, 0},
                            {{"b", 1}, 0},   {{"b", 2}, 0},   {{"c", 0}, -100}, {{"c", 1}, -100},
                            {{"c", 2}, -100}};
  auto games = det_games(pool, 20);
  auto t = build_pair_table(games);
  EloOptions eo;
  eo.anchor = EloAnchor::mean;
  auto elo = rate_pool(t, eo, boot(300));
  auto st = seed_bootstrap(t, eo, {}, boot(300));
  const int a = 0;
  ASSERT_EQ(t.methods[a], "a");
  // Game level: the policies are fixed, 20 games a seat pin a's mean rating
  // to some tens of points. Seed level: a resample has 0..3 copies of the bad
  // seed, which moves a's mean rating by hundreds.
  EXPECT_GT(width(st.elo[a]), 3 * width(elo.method_ci[a]))
      << "seeds [" << st.elo[a].lo << ", " << st.elo[a].hi << "], games [" << elo.method_ci[a].lo << ", "
      << elo.method_ci[a].hi << "]";
  EXPECT_GT(width(st.elo[a]), 200);
  EXPECT_LE(st.elo[a].lo, elo.method_rating[a]);
  EXPECT_GE(st.elo[a].hi, elo.method_rating[a]);
  // The same for the win rate: the bad seed loses nearly everything.
  auto agg = aggregate(t, int64_t(games.size()));
  EXPECT_GT(width(st.wr[a]), 0.15);
  EXPECT_LE(st.wr[a].lo, agg.methods[a].all.win_rate.mean);
  EXPECT_GE(st.wr[a].hi, agg.methods[a].all.win_rate.mean);
  // Nobody violates: SR is 1 in every replicate.
  EXPECT_DOUBLE_EQ(st.sr[a].lo, 1.0);
  EXPECT_DOUBLE_EQ(st.sr[a].hi, 1.0);
  EXPECT_EQ(st.seeds, (std::vector<int>{3, 3, 3}));
  EXPECT_EQ(st.replicates, 300);
  EXPECT_EQ(st.unconverged_replicates, 0);
}

TEST(SeedStats, OneSeedPerMethodGivesIntervalsOfWidthZero) {
  std::vector<Spec> pool = {{{"a", 0}, 200}, {{"b", 0}, 0}, {{"c", 0}, -100, true}};
  auto games = det_games(pool, 10);
  auto t = build_pair_table(games);
  auto elo = rate_pool(t, {}, boot(0));
  auto agg = aggregate(t, int64_t(games.size()));
  auto st = seed_bootstrap(t, {}, {}, boot(50));
  for (int m = 0; m < 3; ++m) {
    EXPECT_NEAR(st.elo[m].lo, elo.method_rating[m], 1e-6) << m;
    EXPECT_NEAR(st.elo[m].hi, elo.method_rating[m], 1e-6) << m;
    EXPECT_NEAR(st.wr[m].lo, agg.methods[m].all.win_rate.mean, 1e-12) << m;
    EXPECT_NEAR(st.wr[m].hi, agg.methods[m].all.win_rate.mean, 1e-12) << m;
    EXPECT_NEAR(st.sr[m].lo, agg.methods[m].all.safe_rate.mean, 1e-12) << m;
  }
  EXPECT_DOUBLE_EQ(st.sr[2].hi, 0.0);  // c violates in every game
  // No replicates: no intervals.
  auto none = seed_bootstrap(t, {}, {}, boot(0));
  EXPECT_TRUE(std::isnan(none.elo[0].lo));
  EXPECT_TRUE(none.elo_reps.empty());
}

TEST(SeedStats, ClusterBootstrapIsSeededAndIndependentOfThreads) {
  auto games = test::synthetic_games(test::paper_like_methods(), 3, 4, true, 8);
  auto t = build_pair_table(games);
  auto one = seed_bootstrap(t, {}, {}, boot(40, 5, 1));
  auto three = seed_bootstrap(t, {}, {}, boot(40, 5, 3));
  EXPECT_EQ(one.elo_reps, three.elo_reps);
  EXPECT_EQ(one.wr_reps, three.wr_reps);
  EXPECT_EQ(one.sr_reps, three.sr_reps);
  auto other = seed_bootstrap(t, {}, {}, boot(40, 6, 1));
  EXPECT_NE(one.elo_reps, other.elo_reps);
  for (size_t m = 0; m < one.methods.size(); ++m) {
    EXPECT_LE(one.wr[m].lo, one.wr[m].hi);
    EXPECT_GE(one.wr[m].lo, 0.0);
    EXPECT_LE(one.wr[m].hi, 1.0);
  }
}

// --- the report -----------------------------------------------------------------

namespace {

// S2C far above the rest with `seeds` seeds; ET† is ET's policy made safe:
// ET violates in every game, ET† never, with the same strength.
std::vector<GameRecord> claim_games(int seeds) {
  std::vector<Spec> pool;
  for (int s = 0; s < seeds; ++s) {
    pool.push_back({{"s2c", s}, 400 + 10.0 * s});
    pool.push_back({{"et", s}, 0 + 5.0 * s, true});
    pool.push_back({{"et+f", s}, 0 + 5.0 * s});
    pool.push_back({{"nom", s}, -100 - 5.0 * s});
  }
  return det_games(pool, 8);
}

ReportOptions opts(int replicates = 200) {
  ReportOptions o;
  o.bootstrap.replicates = replicates;
  o.bootstrap.seed = 9;
  o.figures = false;
  return o;
}

const Claim* find_claim(const std::vector<Claim>& cs, const std::string& id) {
  for (const auto& c : cs)
    if (c.id == id) return &c;
  return nullptr;
}

}  // namespace

TEST(ReportSeedStats, HeadlineDecidesTheClaimsWithSixSeeds) {
  auto e = evaluate({"symmetric", claim_games(6), {}, "six.csv"}, opts());
  auto cs = headline_claims(e);
  const Claim* elo = find_claim(cs, "elo_first");
  ASSERT_NE(elo, nullptr);
  EXPECT_EQ(elo->verdict, Verdict::holds) << elo->detail;
  EXPECT_GT(elo->estimate, 200);
  EXPECT_GT(elo->ci.lo, 0);
  EXPECT_DOUBLE_EQ(elo->p, 1.0 / 64);  // every seed of S2C above its runner-up seed
  EXPECT_EQ(elo->seeds, 6);
  const Claim* wr = find_claim(cs, "wr_first");
  ASSERT_NE(wr, nullptr);
  EXPECT_EQ(wr->verdict, Verdict::holds) << wr->detail;
  // ET† against ET: SR 0 -> 1 in every seed.
  const Claim* sr = find_claim(cs, "filtered_sr:et");
  ASSERT_NE(sr, nullptr);
  EXPECT_EQ(sr->verdict, Verdict::holds) << sr->detail;
  EXPECT_DOUBLE_EQ(sr->estimate, 1.0);
  // Same strength, the violation decides nothing here: WR unchanged.
  const Claim* wrf = find_claim(cs, "filtered_wr:et");
  ASSERT_NE(wrf, nullptr);
  EXPECT_EQ(wrf->verdict, Verdict::holds) << wrf->detail;
  const Claim* all = find_claim(cs, "filtered");
  ASSERT_NE(all, nullptr);
  EXPECT_EQ(all->verdict, Verdict::holds) << all->detail;
  ASSERT_NE(find_claim(cs, "lowest_expl"), nullptr);

  // The headline opens the results and states the verdicts.
  ReportInput in;
  in.title = "Six seeds";
  in.results = {{"symmetric", claim_games(6), {}, "six.csv"}};
  const std::string md = report_markdown(in, {e}, opts());
  const size_t results = md.find("## Results (Table I analogue)"), head = md.find("### Headline");
  ASSERT_NE(results, std::string::npos);
  ASSERT_NE(head, std::string::npos);
  EXPECT_LT(results, head);
  EXPECT_EQ(md.find("##", results + 2), head) << "the headline is the first thing in the results";
  const size_t line = md.find("- S2C first by Elo, clear of the best other method (");
  ASSERT_NE(line, std::string::npos) << md;
  const std::string l = md.substr(line, md.find('\n', line) - line);
  EXPECT_NE(l.find(": **holds**. S2C − "), std::string::npos) << l;
  EXPECT_EQ(md.find("one-seed run"), std::string::npos);
}

TEST(ReportSeedStats, ThreeSeedsCannotReachTheTestsLevel) {
  // The same pool with 3 seeds: the smallest possible p is 1/8, so S2C's
  // clear lead is undecided, and the headline says why.
  auto e = evaluate({"symmetric", claim_games(3), {}, "three.csv"}, opts());
  auto cs = headline_claims(e);
  EXPECT_EQ(find_claim(cs, "elo_first")->verdict, Verdict::undecided);
  EXPECT_DOUBLE_EQ(find_claim(cs, "elo_first")->p, 1.0 / 8);
  const std::string h = headline({e});
  EXPECT_NE(h.find("smallest possible p is 2^-3 = 0.125"), std::string::npos) << h;
  EXPECT_NE(h.find("at least 5 seeds"), std::string::npos) << h;
}

TEST(ReportSeedStats, OneSeedSaysInItsFirstLinesWhatItCannotShow) {
  ReportInput in;
  in.title = "One seed";
  in.results = {{"symmetric", claim_games(1), {}, "one.csv"}};
  auto e = evaluate(in.results[0], opts());
  for (const auto& c : headline_claims(e))
    EXPECT_TRUE(c.verdict == Verdict::undecided || c.verdict == Verdict::untested) << c.id << " " << c.detail;
  const std::string md = report_markdown(in, {e}, opts());
  const size_t note = md.find("What a one-seed run can and cannot show");
  ASSERT_NE(note, std::string::npos);
  EXPECT_LT(note, md.find("## Setup"));
  EXPECT_NE(md.find("seed-level claims cannot be decided"), std::string::npos);
  EXPECT_NE(md.find("these intervals have width 0"), std::string::npos);
}

TEST(ReportSeedStats, SectionsAndCsvFiles) {
  test::ScratchDir dir("seedstats_report");
  ReportInput in;
  in.title = "Sections";
  in.results = {{"symmetric", claim_games(3), {}, "three.csv"}};
  auto out = write_report(in, opts(50), dir.path);
  const auto& e = out.evaluations.at(0);
  const std::string md = read_file(dir.path + "/report.md");
  for (const char* s : {"### Seed-level statistics", "Elo CI, seeds", "Paired by seed", "### Empirical exploitability",
                        "Split sample [95 % CI]", "Full-sample max (biased up)", "**One-sided cells:**",
                        "`exploit.csv`", "`seedstats.csv`", "`claims.csv`", "`cells.csv`"})
    EXPECT_NE(md.find(s), std::string::npos) << "report.md lacks: " << s;
  // Every cell of these deterministic games is one-sided or split: the count
  // in the text is the computed one.
  const auto& c = e.split.cells;
  EXPECT_EQ(c.cells, int64_t(2 * (12 * 11 / 2)));
  EXPECT_NE(md.find("**One-sided cells:** " + std::to_string(c.one_sided) + " of the " + std::to_string(c.cells)),
            std::string::npos);
  EXPECT_EQ(md.find("nan"), std::string::npos);

  auto rows = csv_parse(read_file(dir.path + "/exploit.csv"));
  ASSERT_EQ(rows.size(), 1u + 4 + 12);  // header, methods, players
  EXPECT_EQ(rows[0][5], "split");
  EXPECT_EQ(rows[1][1], "method");
  EXPECT_EQ(rows[5][1], "player");
  auto ss = csv_parse(read_file(dir.path + "/seedstats.csv"));
  ASSERT_EQ(ss.size(), 1u + 4);
  EXPECT_EQ(ss[0][7], "elo_seeds_lo");
  for (size_t r = 1; r < ss.size(); ++r)
    for (size_t k = 0; k < ss[r].size(); ++k) EXPECT_FALSE(ss[r][k].empty()) << r << " " << ss[0][k];
  auto cl = csv_parse(read_file(dir.path + "/claims.csv"));
  ASSERT_GE(cl.size(), 1u + 6);
  EXPECT_EQ(cl[1][1], "elo_first");
  EXPECT_EQ(cl[1][2], "undecided");
  auto cc = csv_parse(read_file(dir.path + "/cells.csv"));
  ASSERT_EQ(cc.size(), 2u);
  EXPECT_EQ(cc[1][1], std::to_string(c.cells));
  // table.csv keeps its columns.
  auto tc = csv_parse(read_file(dir.path + "/table.csv"));
  EXPECT_EQ(tc[0], (std::vector<std::string>{"game", "method", "display", "seeds", "games", "wr_mean", "wr_std",
                                             "sr_mean", "sr_std", "draw_rate_mean", "interventions_mean", "elo",
                                             "elo_lo", "elo_hi", "elo_seed_std", "exploitability_mean",
                                             "exploitability_std", "paper_wr_mean", "paper_wr_std", "paper_sr_mean",
                                             "paper_sr_std"}));
}

namespace {

// Trained best responses to every player of claim_games(seeds): S2C's J
// (0.1 + 0.02 s) below every other method's (ET† 0.5 + 0.02 s, the lowest of
// the rest), 200 games each.
std::vector<TrainedResponse> claim_responses(int seeds) {
  std::vector<TrainedResponse> out;
  auto add = [&](const std::string& m, int s, double j) {
    TrainedResponse r;
    r.player = {m, s};
    const int64_t n = 200, w = int64_t(std::lround(n * (1 + j) / 2));
    r.trained = {w, 0, n - w};
    r.untrained = {n / 4, 0, n - n / 4};
    r.ci = {j - 0.1, j + 0.1};
    out.push_back(r);
  };
  for (int s = 0; s < seeds; ++s) {
    add("s2c", s, 0.1 + 0.02 * s);
    add("et", s, 0.7 + 0.02 * s);
    add("et+f", s, 0.5 + 0.02 * s);
    add("nom", s, 0.9);
  }
  return out;
}

}  // namespace

TEST(ReportSeedStats, TrainedBestResponsesGiveAClaimASectionAndAFile) {
  test::ScratchDir dir("trained_report");
  ReportInput in;
  in.title = "Trained";
  GameResults r{"symmetric", claim_games(6), {}, "six.csv"};
  r.responses = claim_responses(6);
  r.responses_about = "A fresh ET policy trained for 5 iterations.";
  in.results = {r};
  auto out = write_report(in, opts(200), dir.path);
  const auto& e = out.evaluations.at(0);
  auto cs = headline_claims(e);
  const Claim* c = find_claim(cs, "lowest_trained");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->versus, "et+f");
  EXPECT_EQ(c->verdict, Verdict::holds) << c->detail;
  EXPECT_NEAR(c->estimate, 0.4, 0.01);
  EXPECT_GT(c->ci.lo, 0.3);
  EXPECT_DOUBLE_EQ(c->p, 1.0 / 64);  // every seed of S2C below ET†'s
  EXPECT_EQ(c->seeds, 6);
  const std::string md = read_file(dir.path + "/report.md");
  for (const char* s : {"### Exploitability by a trained best response", "A fresh ET policy trained for 5 iterations.",
                        "J trained, mean [95 % CI]", "CI width", "`exploit_symmetric.csv`",
                        "S2C the lowest exploitability (trained best response), below the lowest other method (ET†)"})
    EXPECT_NE(md.find(s), std::string::npos) << "report.md lacks: " << s;
  EXPECT_LT(md.find("### Empirical exploitability"), md.find("### Exploitability by a trained best response"));
  EXPECT_EQ(md.find("nan"), std::string::npos);
  auto rows = csv_parse(read_file(dir.path + "/exploit_symmetric.csv"));
  ASSERT_EQ(rows.size(), 1u + 24);
  EXPECT_EQ(rows[0][6], "j");
  auto ex = csv_parse(read_file(dir.path + "/exploit.csv"));
  ASSERT_EQ(ex[0].back(), "trained_hi");
  // The method row of S2C: J mean 0.15 with an interval that holds it.
  bool found = false;
  for (const auto& row : ex)
    if (row[1] == "method" && row[2] == "s2c") {
      found = true;
      EXPECT_NEAR(std::stod(row[ex[0].size() - 4]), 0.15, 1e-9);
      EXPECT_LT(std::stod(row[ex[0].size() - 2]), 0.15);
      EXPECT_GT(std::stod(row[ex[0].size() - 1]), 0.15);
    }
  EXPECT_TRUE(found);

  // Without responses: no claim, no section, no file.
  test::ScratchDir plain("trained_report_none");
  ReportInput none;
  none.results = {{"symmetric", claim_games(6), {}, "six.csv"}};
  auto o2 = write_report(none, opts(50), plain.path);
  EXPECT_EQ(find_claim(headline_claims(o2.evaluations.at(0)), "lowest_trained"), nullptr);
  EXPECT_EQ(read_file(plain.path + "/report.md").find("trained best response,"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(plain.path + "/exploit_symmetric.csv"));
}
