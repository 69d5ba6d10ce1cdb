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
