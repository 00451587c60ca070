// Exports and the Table II report on a hand-made set of rounds, overrides
// applied while the originals stay; CSV and JSON parse back.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "backend/base/csv.h"
#include "backend/base/error.h"
#include "backend/trial/export.h"
#include "tests/trial/trial_fixtures.h"

using namespace s2c;
using namespace s2c::trial;
using namespace s2c::trial::testing;

namespace {

struct Fixture {
  std::filesystem::path dir = temp_dir();
  TrialStore store{(dir / "trials.db").string()};
  int64_t overridden = 0, voided = 0, aborted = 0, same_override = 0;

  Fixture() {
    int64_t sid = add_session(store);
    // s2c attacking: 2 touchdowns, 1 robot-fault contact loss, 1 time out the
    // operator overrides to a robot win, 1 voided, 1 aborted.
    add_round(store, sid, {"s2c", "attacker", "robot", "touchdown", "", true, 2.0, 5.0});
    add_round(store, sid, {"s2c", "attacker", "robot", "touchdown", "", true, 2.4, 6.0});
    add_round(store, sid, {"s2c", "attacker", "human", "contact", "robot", false, 1.6, 4.0});
    overridden = add_round(store, sid, {"s2c", "attacker", "human", "time_out", "", true, 2.0, 5.0});
    store.annotate(overridden, 1, "human left the field first", "robot");
    voided = add_round(store, sid, {"s2c", "attacker", "robot", "touchdown", "", true, 9.0, 9.0});
    store.annotate(voided, 2, "", "human");
    store.annotate(voided, 3, "tracker swapped, void", "void");  // the latest override wins
    aborted = store.create_round({sid, "s2c", "attacker", "asymmetric", 5, ""});
    store.start_round(aborted, 6);
    store.abort_round(aborted, 7, "e-stop");
    // ET defending: one time out (overridden to the same winner: no change), one touchdown loss.
    same_override = add_round(store, sid, {"et", "defender", "robot", "time_out", "", true, std::nullopt, 3.0});
    store.annotate(same_override, 4, "", "robot");
    add_round(store, sid, {"et", "defender", "human", "touchdown", "", true, 1.0, 2.0});
  }
};

}  // namespace

TEST(Export, MeanAndSampleStd) {
  auto [m, s] = mean_std({2.0, 2.4, 1.6, 2.0});
  EXPECT_DOUBLE_EQ(m, 2.0);
  EXPECT_NEAR(s, std::sqrt(0.32 / 3), 1e-12);
  auto [m1, s1] = mean_std({3.5});
  EXPECT_DOUBLE_EQ(m1, 3.5);
  EXPECT_DOUBLE_EQ(s1, 0.0);
  EXPECT_EQ(utc_iso(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(utc_iso(1'700'000'000'123'456), "2023-11-14T22:13:20.123Z");
}

TEST(Export, OverridesApplyWhileOriginalsStay) {
  Fixture f;
  auto views = load_rounds(f.store);
  ASSERT_EQ(views.size(), 8u);
  const RoundView* o = nullptr;
  const RoundView* v = nullptr;
  const RoundView* same = nullptr;
  for (const auto& x : views) {
    if (x.round.id == f.overridden) o = &x;
    if (x.round.id == f.voided) v = &x;
    if (x.round.id == f.same_override) same = &x;
  }
  ASSERT_TRUE(o && v && same);
  EXPECT_EQ(o->round.winner, "human");  // the original
  EXPECT_EQ(o->round.cause, "time_out");
  EXPECT_EQ(o->winner, "robot");        // applied
  EXPECT_EQ(o->cause, "override");
  EXPECT_TRUE(o->counted);
  EXPECT_TRUE(v->is_void);
  EXPECT_FALSE(v->counted);
  EXPECT_EQ(v->outcome_override, "void");
  EXPECT_EQ(same->cause, "time_out");
  EXPECT_EQ(f.store.round(f.overridden)->winner, "human");
}

TEST(Export, ReportNumbersOnAHandMadeSet) {
  Fixture f;
  auto rows = compute_report(load_rounds(f.store));
  ASSERT_EQ(rows.size(), 2u);
  const ReportRow& a = rows[0];
  EXPECT_EQ(a.method, "s2c");
  EXPECT_EQ(a.role, "attacker");
  EXPECT_EQ(a.task, "TDR");
  EXPECT_EQ(a.n, 4);
  EXPECT_EQ(a.left_out, 2);
  EXPECT_DOUBLE_EQ(a.task_rate, 0.5);   // two touchdowns; the override win is not one
  EXPECT_DOUBLE_EQ(a.win_rate, 0.75);
  EXPECT_DOUBLE_EQ(a.safe_rate, 0.75);
  EXPECT_EQ(a.hps_n, 4);
  EXPECT_DOUBLE_EQ(a.hps_mean, 2.0);
  EXPECT_NEAR(a.hps_std, std::sqrt(0.32 / 3), 1e-12);
  EXPECT_DOUBLE_EQ(a.hpa_mean, 5.0);
  EXPECT_NEAR(a.hpa_std, std::sqrt(2.0 / 3), 1e-12);

  const ReportRow& d = rows[1];
  EXPECT_EQ(d.method, "et");
  EXPECT_EQ(d.role, "defender");
  EXPECT_EQ(d.task, "TOR");
  EXPECT_EQ(d.n, 2);
  EXPECT_DOUBLE_EQ(d.task_rate, 0.5);
  EXPECT_DOUBLE_EQ(d.safe_rate, 1.0);
  EXPECT_EQ(d.hps_n, 1);
  EXPECT_DOUBLE_EQ(d.hps_mean, 1.0);
  EXPECT_DOUBLE_EQ(d.hps_std, 0.0);
  EXPECT_DOUBLE_EQ(d.hpa_mean, 2.5);
  EXPECT_NEAR(d.hpa_std, std::sqrt(0.5), 1e-12);

  std::string md = report_markdown(rows);
  EXPECT_NE(md.find("## Robot attacking"), std::string::npos) << md;
  EXPECT_NE(md.find("## Robot defending"), std::string::npos) << md;
  EXPECT_NE(md.find("| s2c | 50.0 | 75.0 | 75.0 | 2.00 ± 0.33 | 5.00 ± 0.82 | 4 | 2 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| et | 50.0 | 100.0 | 50.0 | 1.00 ± 0.00 | 2.50 ± 0.71 | 2 | 0 |"),
            std::string::npos)
      << md;
  EXPECT_LT(md.find("Robot attacking"), md.find("Robot defending"));
}

TEST(Export, CsvParsesBackWithOriginalsAndOverrides) {
  Fixture f;
  auto views = load_rounds(f.store);
  auto rows = csv_parse(rounds_csv(views));
  ASSERT_EQ(rows.size(), views.size() + 1);
  const auto& head = rows[0];
  auto col = [&](const std::string& name) {
    auto it = std::find(head.begin(), head.end(), name);
    EXPECT_NE(it, head.end()) << name;
    return static_cast<size_t>(it - head.begin());
  };
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), head.size());
    if (rows[i][col("id")] != std::to_string(f.overridden)) continue;
    EXPECT_EQ(rows[i][col("winner")], "human");
    EXPECT_EQ(rows[i][col("outcome_override")], "robot");
    EXPECT_EQ(rows[i][col("effective_winner")], "robot");
    EXPECT_EQ(rows[i][col("effective_cause")], "override");
    EXPECT_EQ(rows[i][col("counted")], "1");
    EXPECT_EQ(rows[i][col("annotations")], "human left the field first");
    EXPECT_DOUBLE_EQ(std::stod(rows[i][col("hps")]), 2.0);
  }
  bool saw_aborted = false;
  for (size_t i = 1; i < rows.size(); ++i)
    if (rows[i][col("id")] == std::to_string(f.aborted)) {
      saw_aborted = true;
      EXPECT_EQ(rows[i][col("state")], "aborted");
      EXPECT_EQ(rows[i][col("aborted_reason")], "e-stop");
      EXPECT_EQ(rows[i][col("counted")], "0");
      EXPECT_EQ(rows[i][col("hps")], "");
    }
  EXPECT_TRUE(saw_aborted);
}

TEST(Export, JsonParsesBackWithReport) {
  Fixture f;
  auto j = nlohmann::json::parse(rounds_json(load_rounds(f.store)));
  EXPECT_EQ(j["format"], "s2c-trials");
  ASSERT_EQ(j["rounds"].size(), 8u);
  for (const auto& r : j["rounds"]) {
    if (r["id"] != f.voided) continue;
    EXPECT_EQ(r["winner"], "robot");
    EXPECT_EQ(r["effective"]["void"], true);
    EXPECT_EQ(r["effective"]["counted"], false);
    EXPECT_EQ(r["annotations"].size(), 2u);
    EXPECT_EQ(r["annotations"][1]["text"], "tracker swapped, void");
  }
  ASSERT_EQ(j["report"].size(), 2u);
  EXPECT_EQ(j["report"][0]["n"], 4);
  EXPECT_DOUBLE_EQ(j["report"][0]["task_rate"].get<double>(), 0.5);
  EXPECT_TRUE(j["rounds"][0]["started_us"].is_number());
}

TEST(Export, FormatNames) {
  EXPECT_EQ(parse_export_format("csv"), ExportFormat::csv);
  EXPECT_EQ(parse_export_format("report"), ExportFormat::report);
  EXPECT_THROW(parse_export_format("xlsx"), InputError);
  EXPECT_NE(report_markdown({}).find("No rounds"), std::string::npos);
}
