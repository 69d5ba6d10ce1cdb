#include "tools/monitor/monitor_model.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace camrl::monitor {
namespace {

using transport::RoleStats;

RoleStats Stats(const std::string& role, std::uint32_t id, double t_s,
                std::vector<std::pair<std::string, double>> values) {
  RoleStats r;
  r.role = role;
  r.id = id;
  r.time_ns = static_cast<std::uint64_t>(t_s * 1e9);
  r.values = std::move(values);
  return r;
}

std::vector<RoleStats> Experiment(double t, double inserted, double actor0_steps) {
  return {
      Stats("actor", 0, t, {{"env_steps", actor0_steps}, {"steps_per_s", 400}, {"episodes", 12},
                            {"mean_final_error", 0.25}, {"mean_episode_reward", -3.5}, {"epsilon", 0.8},
                            {"weights_version", 7}, {"flow_blocked_s", 0.5}, {"cpu_percent", 5}}),
      Stats("actor", 1, t, {{"env_steps", 10}, {"steps_per_s", 0}, {"episodes", 0}, {"epsilon", 0.9},
                            {"weights_version", 9}}),
      Stats("learner", 0, t, {{"updates", 500}, {"total_updates", 1500}, {"updates_per_s", 50}, {"loss", 0.02},
                              {"mean_q", 1.5}, {"weights_version", 10}, {"eval_update", 400},
                              {"eval_tilt_deg", 3.25}, {"eval_pan_deg", 4.5}, {"eval_final_error", 0.1},
                              {"best_score", 7.75}, {"best_update", 400}, {"cpu_percent", 180}}),
      Stats("replay", 0, t, {{"size", 3000}, {"capacity", 6000}, {"transitions_inserted", inserted},
                             {"transitions_sampled", 16000}, {"insert_waits", 2}, {"insert_blocked_s", 0.3},
                             {"sample_waits", 5}, {"sample_blocked_s", 1.25}, {"chunks_staged", 1},
                             {"staging_capacity", 64}, {"flow_accepting", 1}, {"cpu_percent", 6.4}}),
  };
}

TEST(MonitorModel, ReportsEveryRoleFromItsStats) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(100, 3000, 1500), 0);
  const MonitorSnapshot s = m.Snapshot(0.5);
  ASSERT_TRUE(s.complete());
  EXPECT_TRUE(s.missing().empty());
  ASSERT_EQ(s.actors.size(), 2u);
  EXPECT_EQ(s.actors[0].steps_per_s, 400);
  EXPECT_EQ(s.actors[0].episode_error, 0.25);
  EXPECT_EQ(s.actors[0].exploration, 0.8);
  EXPECT_EQ(s.actors[1].episode_error, -1);  // no episode finished yet
  EXPECT_EQ(s.learner.updates, 500);
  EXPECT_DOUBLE_EQ(s.learner.eta_s, 20);  // 1000 updates left at 50/s
  EXPECT_TRUE(s.learner.has_eval);
  EXPECT_TRUE(s.learner.eval_dcs);
  EXPECT_EQ(s.learner.eval_a, 3.25);
  EXPECT_EQ(s.replay.size, 3000);
  EXPECT_EQ(s.replay.sample_waits, 5);
  EXPECT_EQ(s.replay.insert_rate, -1);  // one observation: no rate yet
}

TEST(MonitorModel, ReportsEachProcesssCpuUse) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(100, 3000, 1500), 0);
  const MonitorSnapshot s = m.Snapshot(0);
  EXPECT_EQ(s.learner.cpu_percent, 180);
  EXPECT_EQ(s.replay.cpu_percent, 6.4);
  EXPECT_EQ(s.actors[0].cpu_percent, 5);
  EXPECT_EQ(s.actors[1].cpu_percent, -1);  // a publisher that does not say
}

TEST(MonitorModel, WeightsLagIsTheLearnersVersionMinusTheActors) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(1, 0, 0), 0);
  const MonitorSnapshot s = m.Snapshot(0);
  EXPECT_EQ(s.actors[0].version_lag, 3);
  EXPECT_EQ(s.actors[1].version_lag, 1);
}

TEST(MonitorModel, ActorAheadOfTheLearnersLastStatsHasNoLag) {
  MonitorModel m("exp", 208);
  auto stats = Experiment(1, 0, 0);
  stats[0].values.push_back({"weights_version", 12});  // RoleStats::Get takes the first
  stats[0].values.erase(stats[0].values.begin() + 6);   // drop the old "weights_version"
  m.Observe(stats, 0);
  const MonitorSnapshot s = m.Snapshot(0);
  EXPECT_EQ(s.actors[0].weights_version, 12);
  EXPECT_EQ(s.actors[0].version_lag, 0);
}

TEST(MonitorModel, NoLagWithoutALearner) {
  MonitorModel m("exp", 208);
  auto stats = Experiment(1, 0, 0);
  stats.erase(stats.begin() + 2);  // the learner
  m.Observe(stats, 0);
  const MonitorSnapshot s = m.Snapshot(0);
  EXPECT_FALSE(s.complete());
  EXPECT_EQ(s.missing(), std::vector<std::string>{"learner"});
  EXPECT_EQ(s.actors[0].version_lag, -1);
}

TEST(MonitorModel, InsertRateComesFromThePublishersClock) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(100, 3000, 0), 0);
  // The monitor sees the next publication late (monitor clock +5 s), but the replay says it
  // was made 2 s after the first: 800 transitions in 2 s.
  m.Observe(Experiment(102, 3800, 0), 5);
  EXPECT_DOUBLE_EQ(m.Snapshot(5).replay.insert_rate, 400);
}

TEST(MonitorModel, ReplayRestartResetsTheRate) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(100, 3000, 0), 0);
  m.Observe(Experiment(10, 50, 0), 1);  // new process: its clock and counter start again
  EXPECT_EQ(m.Snapshot(1).replay.insert_rate, -1);
}

TEST(MonitorModel, SilentPublisherBecomesStaleAndTheExperimentOver) {
  MonitorModel m("exp", 208, /*stale_after_s=*/5);
  m.Observe(Experiment(1, 0, 0), 0);
  EXPECT_FALSE(m.Snapshot(4).experiment_over());
  auto later = Experiment(1, 0, 0);  // same time stamps: nothing new published
  m.Observe(later, 6);
  const MonitorSnapshot s = m.Snapshot(6);
  EXPECT_TRUE(s.learner.stale);
  EXPECT_TRUE(s.actors[0].stale);
  EXPECT_DOUBLE_EQ(s.actors[0].age_s, 6);
  EXPECT_TRUE(s.experiment_over());
}

TEST(MonitorModel, FreshPublicationKeepsAProcessLive) {
  MonitorModel m("exp", 208, 5);
  m.Observe(Experiment(1, 0, 0), 0);
  m.Observe(Experiment(7, 10, 0), 6);
  EXPECT_FALSE(m.Snapshot(6).learner.stale);
  EXPECT_FALSE(m.Snapshot(6).experiment_over());
}

TEST(MonitorModel, StopRequestEndsTheExperiment) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(1, 0, 0), 0);
  m.SetStop(true, "learner: total_updates reached");
  const MonitorSnapshot s = m.Snapshot(0);
  EXPECT_TRUE(s.experiment_over());
  EXPECT_NE(FormatText(s).find("STOP requested: learner: total_updates reached"), std::string::npos);
}

TEST(MonitorModel, FlowStateOverridesTheReplaysStatsAdmission) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(1, 0, 0), 0);
  m.SetFlow(false, 64, 64);
  const MonitorSnapshot s = m.Snapshot(0);
  EXPECT_FALSE(s.replay.accepting);
  EXPECT_EQ(s.replay.staged, 64);
  EXPECT_NE(FormatText(s).find("NOT accepting"), std::string::npos);
}

TEST(MonitorFormat, TextShowsEveryFigure) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(100, 3000, 1500), 0);
  const std::string t = FormatText(m.Snapshot(0));
  for (const char* want : {"experiment 'exp' on DDS domain 208", "upd 500/1500  50.0/s", "loss 0.02",
                           "last eval @400: tilt 3.25 pan 4.50 deg", "size 3000/6000 (50%)",
                           "inserts blocked 2 (0.3 s)", "samples blocked 5 (1.2 s)", "staged 1/64", "eps",
                           "0.2500", "0.800"}) {
    EXPECT_NE(t.find(want), std::string::npos) << want << "\n" << t;
  }
  EXPECT_EQ(t.find('\033'), std::string::npos);  // escape codes are the terminal's business
}

TEST(MonitorFormat, TextShowsEachProcesssCpuInItsRow) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(100, 3000, 1500), 0);
  const std::string t = FormatText(m.Snapshot(0));
  auto line_with = [&t](const std::string& start) {
    const std::size_t at = t.find("\n" + start);
    return at == std::string::npos ? std::string() : t.substr(at + 1, t.find('\n', at + 1) - at - 1);
  };
  EXPECT_NE(line_with("learner  upd").find("cpu 180%"), std::string::npos) << t;
  EXPECT_NE(line_with("replay   size").find("cpu 6%"), std::string::npos) << t;
  const std::string header = line_with("actor  ");
  EXPECT_EQ(header.substr(header.size() - 3), "cpu") << header;
  const std::string actor0 = line_with("    0  "), actor1 = line_with("    1  ");
  EXPECT_EQ(actor0.substr(actor0.size() - 5), "   5%") << actor0;
  EXPECT_EQ(actor1.substr(actor1.size() - 5), "    -") << actor1;
}

TEST(MonitorFormat, TextSaysWhatToDoWhenNothingIsHeard) {
  MonitorModel m("nobody", 209);
  const std::string t = FormatText(m.Snapshot(3));
  EXPECT_NE(t.find("camrl run --config FILE"), std::string::npos) << t;
}

TEST(MonitorFormat, JsonIsOneLineWithActorsReplayAndLearner) {
  MonitorModel m("exp", 208);
  m.Observe(Experiment(100, 3000, 1500), 0);
  const std::string line = FormatJson(m.Snapshot(0));
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["experiment"], "exp");
  EXPECT_TRUE(j["complete"].get<bool>());
  ASSERT_EQ(j["actors"].size(), 2u);
  EXPECT_EQ(j["actors"][0]["version_lag"], 3);
  EXPECT_EQ(j["actors"][1]["epsilon"], 0.9);
  EXPECT_EQ(j["replay"]["size"], 3000);
  EXPECT_EQ(j["learner"]["updates"], 500);
  EXPECT_EQ(j["learner"]["eval"]["pan_deg"], 4.5);
  EXPECT_EQ(j["learner"]["cpu_percent"], 180);
  EXPECT_EQ(j["replay"]["cpu_percent"], 6.4);
  EXPECT_EQ(j["actors"][0]["cpu_percent"], 5);
  EXPECT_EQ(j["actors"][1]["cpu_percent"], -1);
}

TEST(MonitorFormat, JsonMarksAbsentRolesNull) {
  MonitorModel m("exp", 208);
  const auto j = nlohmann::json::parse(FormatJson(m.Snapshot(0)));
  EXPECT_TRUE(j["learner"].is_null());
  EXPECT_TRUE(j["replay"].is_null());
  EXPECT_TRUE(j["actors"].empty());
  EXPECT_EQ(j["missing"].size(), 3u);
}

}  // namespace
}  // namespace camrl::monitor
