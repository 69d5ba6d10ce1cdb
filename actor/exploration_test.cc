#include "actor/exploration.h"

#include <cmath>

#include <gtest/gtest.h>

namespace camrl::actor {
namespace {

TEST(LinearSchedule, FollowsThePaperEpsilonFrom1To01Over95000Steps) {
  EXPECT_DOUBLE_EQ(LinearSchedule(1.0, 0.1, 95000, 0), 1.0);
  EXPECT_NEAR(LinearSchedule(1.0, 0.1, 95000, 47500), 0.55, 1e-12);
  EXPECT_DOUBLE_EQ(LinearSchedule(1.0, 0.1, 95000, 95000), 0.1);
  EXPECT_DOUBLE_EQ(LinearSchedule(1.0, 0.1, 95000, 1000000), 0.1);
}

TEST(LinearSchedule, ZeroStepsMeansTheEndValue) {
  EXPECT_DOUBLE_EQ(LinearSchedule(0.1, 0.01, 0, 0), 0.01);
}

TEST(ApexEpsilon, SpansBaseToBaseToThe1PlusAlpha) {
  EXPECT_DOUBLE_EQ(ApexEpsilon(0.4, 7.0, 0, 1), 0.4);
  EXPECT_DOUBLE_EQ(ApexEpsilon(0.4, 7.0, 0, 8), 0.4);
  EXPECT_NEAR(ApexEpsilon(0.4, 7.0, 7, 8), 0.00065536, 1e-10);
  EXPECT_GT(ApexEpsilon(0.4, 7.0, 3, 8), ApexEpsilon(0.4, 7.0, 4, 8));
}

TEST(ApexNoise, LogSpacesTheActorsFromMaxDownToMin) {
  EXPECT_DOUBLE_EQ(ApexNoise(0.5, 0.01, 0, 1), 0.5);
  EXPECT_DOUBLE_EQ(ApexNoise(0.5, 0.01, 0, 4), 0.5);
  EXPECT_NEAR(ApexNoise(0.5, 0.01, 3, 4), 0.01, 1e-12);
  // Equal ratios between neighbours: 0.5, 0.1357, 0.0368, 0.01.
  EXPECT_NEAR(ApexNoise(0.5, 0.01, 1, 4), 0.5 * std::pow(0.02, 1.0 / 3.0), 1e-12);
  EXPECT_NEAR(ApexNoise(0.5, 0.01, 1, 4) / ApexNoise(0.5, 0.01, 0, 4),
              ApexNoise(0.5, 0.01, 2, 4) / ApexNoise(0.5, 0.01, 1, 4), 1e-12);
  EXPECT_DOUBLE_EQ(ApexNoise(0.5, 0.0, 2, 4), 0.0);
}

TEST(GlobalStepEstimator, FallsBackToOwnStepsTimesActors) {
  GlobalStepEstimator g(4);
  EXPECT_EQ(g.Estimate(100), 400u);
  EXPECT_FALSE(g.has_replay_report());
}

TEST(GlobalStepEstimator, UsesTheReplayCountPlusStepsSince) {
  GlobalStepEstimator g(2);
  g.OnReplayInserted(1000, 400);
  EXPECT_EQ(g.Estimate(400), 1000u);
  EXPECT_EQ(g.Estimate(450), 1100u);
}

TEST(GlobalStepEstimator, NeverGoesBackwards) {
  GlobalStepEstimator g(2);
  EXPECT_EQ(g.Estimate(500), 1000u);  // fallback overestimates: replay lags
  g.OnReplayInserted(600, 500);       // replay reports fewer
  EXPECT_EQ(g.Estimate(510), 1000u);
  g.OnReplayInserted(500, 520);       // stale report ignored
  EXPECT_EQ(g.Estimate(800), 1200u);  // 600 + 2 * 300
}

}  // namespace
}  // namespace camrl::actor
