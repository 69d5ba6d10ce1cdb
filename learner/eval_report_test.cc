#include "learner/eval_report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace camrl::learner {
namespace {

env::EvalResult Dcs(double tilt, double pan) {
  env::EvalResult r;
  r.kind = env::EnvKind::kDcs;
  r.episodes = 500;
  r.tilt_error_deg = tilt;
  r.pan_error_deg = pan;
  return r;
}

EvalReport Report() {
  EvalReport r;
  r.kind = env::EnvKind::kDcs;
  r.train_persons = "01-08";
  r.test_persons = "09-10";
  r.checkpoint = "runs/x/best.ckpt";
  r.best_update = 9000;
  r.learned = {"DDQN hint", Dcs(0.69, 0.72), Dcs(7.17, 3.69)};
  r.stay = {"Stay", Dcs(29.94, 48.24), Dcs(29.37, 48.93)};
  return r;
}

TEST(EvalReport, MarkdownHasStayThenTheLearnedAgentWithBothSplits) {
  const std::string md = EvalReportMarkdown(Report());
  EXPECT_NE(md.find("| Method | Train tilt (deg) | Train pan (deg) | Test tilt (deg) | Test pan (deg) |"),
            std::string::npos) << md;
  const std::size_t stay = md.find("| Stay | 29.94 | 48.24 | 29.37 | 48.93 |");
  const std::size_t ddqn = md.find("| DDQN hint | 0.69 | 0.72 | 7.17 | 3.69 |");
  ASSERT_NE(stay, std::string::npos) << md;
  ASSERT_NE(ddqn, std::string::npos) << md;
  EXPECT_LT(stay, ddqn);
  EXPECT_NE(md.find("update 9000"), std::string::npos);
}

TEST(EvalReport, MissingTestSplitShowsNaAndTheNote) {
  EvalReport r = Report();
  r.learned.test.reset();
  r.stay.test.reset();
  r.test_note = "persons 11-15 not found in /data, not evaluated";
  const std::string md = EvalReportMarkdown(r);
  EXPECT_NE(md.find("| DDQN hint | 0.69 | 0.72 | n/a | n/a |"), std::string::npos) << md;
  EXPECT_NE(md.find("persons 11-15 not found"), std::string::npos);
  auto j = nlohmann::json::parse(EvalReportJson(r));
  EXPECT_TRUE(j["learned"]["test"].is_null());
  EXPECT_EQ(j["test_note"], r.test_note);
}

TEST(EvalReport, AValidationSplitGetsColumnsBetweenTrainAndTest) {
  EvalReport r = Report();
  r.val_persons = "07-08";
  r.train_persons = "01-06";
  r.learned.val = Dcs(3.5, 4.25);
  r.stay.val = Dcs(30.0, 45.0);
  const std::string md = EvalReportMarkdown(r);
  EXPECT_NE(md.find("validation persons 07-08 (model selection)"), std::string::npos) << md;
  EXPECT_NE(md.find("| Train pan (deg) | Val tilt (deg) | Val pan (deg) | Test tilt (deg) |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| DDQN hint | 0.69 | 0.72 | 3.50 | 4.25 | 7.17 | 3.69 |"), std::string::npos) << md;
  auto j = nlohmann::json::parse(EvalReportJson(r));
  EXPECT_EQ(j["val_persons"], "07-08");
  EXPECT_EQ(j["learned"]["val"]["tilt_error_deg"], 3.5);
  EXPECT_EQ(j["stay"]["val"]["pan_error_deg"], 45.0);
  // Without one, the table keeps the paper's columns and the key is empty.
  const std::string plain = EvalReportMarkdown(Report());
  EXPECT_EQ(plain.find("Val "), std::string::npos) << plain;
  EXPECT_EQ(nlohmann::json::parse(EvalReportJson(Report()))["val_persons"], "");
}

TEST(EvalReport, PerPersonAndPerRegionTablesPutStayBesideTheLearnedAgent) {
  EvalReport r = Report();
  for (auto* m : {&r.learned, &r.stay}) {
    const bool learned = m == &r.learned;
    m->train->per_person = {{"01", 250, learned ? 1.0 : 30.0, learned ? 2.0 : 45.0, 0, 0, 0},
                            {"02", 250, learned ? 0.5 : 29.0, learned ? 0.0 : 50.0, 0, 0, 0}};
    m->train->per_region = {{"tilt<=15 pan<=45", 100, learned ? 0.25 : 7.5, learned ? 0.0 : 20.0, 0, 0, 0}};
  }
  const std::string md = EvalReportMarkdown(r);
  EXPECT_NE(md.find("| Person | Split | Episodes | Stay tilt / pan (deg) | DDQN hint tilt / pan (deg) |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("| 02 | train | 250 | 29.00 / 50.00 | 0.50 / 0.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| tilt<=15 pan<=45 | train | 100 | 7.50 / 20.00 | 0.25 / 0.00 |"), std::string::npos) << md;
  auto j = nlohmann::json::parse(EvalReportJson(r));
  EXPECT_EQ(j["learned"]["train"]["per_person"]["02"]["tilt_error_deg"], 0.5);
  EXPECT_EQ(j["stay"]["train"]["per_region"]["tilt<=15 pan<=45"]["episodes"], 100);
  EXPECT_TRUE(j["learned"]["test"]["per_person"].empty());
}

TEST(EvalReport, CcsUsesPositionAndZoomInPixels) {
  EvalReport r = Report();
  r.kind = env::EnvKind::kCcs;
  env::EvalResult c;
  c.kind = env::EnvKind::kCcs;
  c.position_error_px = 48.6;
  c.zoom_error_px = 14.09;
  r.learned = {"DDQN hint", c, std::nullopt};
  r.stay = {"Stay", c, std::nullopt};
  const std::string md = EvalReportMarkdown(r);
  EXPECT_NE(md.find("Train position (px) | Train zoom (px)"), std::string::npos) << md;
  EXPECT_NE(md.find("| 48.60 | 14.09 |"), std::string::npos) << md;
  auto j = nlohmann::json::parse(EvalReportJson(r));
  EXPECT_DOUBLE_EQ(j["learned"]["train"]["position_error_px"].get<double>(), 48.6);
  EXPECT_FALSE(j["learned"]["train"].contains("tilt_error_deg"));
}

TEST(EvalReport, JsonHoldsLearnedAndStayForBothSplits) {
  auto j = nlohmann::json::parse(EvalReportJson(Report()));
  EXPECT_EQ(j["env"], "dcs");
  EXPECT_EQ(j["best_update"], 9000);
  EXPECT_EQ(j["learned"]["method"], "DDQN hint");
  EXPECT_DOUBLE_EQ(j["learned"]["test"]["pan_error_deg"].get<double>(), 3.69);
  EXPECT_DOUBLE_EQ(j["stay"]["train"]["tilt_error_deg"].get<double>(), 29.94);
  EXPECT_EQ(MethodName("ddqn", "hint"), "DDQN hint");
}

}  // namespace
}  // namespace camrl::learner
