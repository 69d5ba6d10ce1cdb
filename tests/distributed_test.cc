// Multi-process tests: real replay, learner, actor and rogue
// processes on loopback, each test on its own DDS domain id and experiment name.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <nlohmann/json.hpp>

#include "tests/cluster.h"

namespace camrl::tests {
namespace {

using std::chrono::seconds;

std::string Logs(const Cluster& c, const std::vector<std::string>& roles) {
  std::string out;
  for (const auto& r : roles) out += "---- " + r + ":\n" + cli::TailOfFile(c.log(r), 12);
  return out;
}

double Stat(const StatsWatch& w, const std::string& role, std::uint32_t id, const std::string& name,
            double fallback = -1) {
  auto s = w.Get(role, id);
  return s ? s->Get(name, fallback) : fallback;
}

void StopActor(Cluster& c, int id) {
  c.actor(id)->Signal(SIGTERM);
  ASSERT_TRUE(c.actor(id)->WaitFor(seconds(15))) << "actor " << id << " ignored SIGTERM";
  EXPECT_EQ(c.actor(id)->exit_code(), 0) << c.actor(id)->DescribeExit();
}

// (a) Every chunk the actors publish is stored or counted as rejected, the actors' weights
// advance, the loss stays finite and the final evaluation beats Stay.
TEST(Distributed, ReplayLearnerTwoActorsAccountForEveryChunkAndBeatStay) {
  Cluster c(201, "dist_a");
  StatsWatch w(c.domain(), c.experiment());
  ASSERT_TRUE(w.ok());
  const std::uint64_t total = 1500;
  c.StartReplay();
  c.StartLearner(total);
  c.StartActor(0, 2);
  c.StartActor(1, 2);
  const std::vector<std::string> roles = {"replay", "learner", "actor-0", "actor-1"};

  double v0 = -1, v1 = -1;
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    v0 = Stat(w, "actor", 0, "weights_version");
    v1 = Stat(w, "actor", 1, "weights_version");
    return v0 > 0 && v1 > 0;
  }, seconds(60))) << "the actors never got weights\n" << Logs(c, roles);

  std::vector<double> losses;
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    const double updates = Stat(w, "learner", 0, "updates", 0);
    if (updates > 0) losses.push_back(Stat(w, "learner", 0, "loss", 0));
    return updates >= 0.6 * total;
  }, seconds(150))) << "the learner is too slow\n" << Logs(c, roles);
  ASSERT_FALSE(losses.empty());
  for (double l : losses) ASSERT_TRUE(std::isfinite(l)) << "loss " << l;
  EXPECT_GT(Stat(w, "actor", 0, "weights_version"), v0);
  EXPECT_GT(Stat(w, "actor", 1, "weights_version"), v1);

  StopActor(c, 0);
  StopActor(c, 1);
  const auto f0 = c.ActorFinal(0), f1 = c.ActorFinal(1);
  ASSERT_TRUE(f0.count("chunks_written") && f1.count("chunks_written")) << Logs(c, roles);
  const double written = f0.at("chunks_written") + f1.at("chunks_written");
  EXPECT_GT(f0.at("chunks_written"), 10);
  EXPECT_GT(f1.at("chunks_written"), 10);
  double stored = 0, rejected = 0;
  StatsWatch::WaitUntil([&] {
    stored = Stat(w, "replay", 0, "chunks_stored", 0);
    rejected = Stat(w, "replay", 0, "chunks_rejected", 0);
    return stored + rejected >= written;
  }, seconds(10));
  EXPECT_EQ(stored + rejected, written) << "stored " << stored << " rejected " << rejected;
  EXPECT_EQ(rejected, 0);
  EXPECT_EQ(Stat(w, "replay", 0, "chunks_missing", 0), 0);

  ASSERT_TRUE(c.learner()->WaitFor(seconds(150))) << Logs(c, roles);
  ASSERT_EQ(c.learner()->exit_code(), 0) << Logs(c, roles);
  ASSERT_TRUE(c.replay()->WaitFor(seconds(15))) << "replay ignored the learner's stop";
  EXPECT_EQ(c.replay()->exit_code(), 0);

  const auto eval = nlohmann::json::parse(ReadFile(c.run_dir() + "/eval.json"), nullptr, false);
  ASSERT_FALSE(eval.is_discarded()) << "no eval.json in " << c.run_dir();
  const auto& learned = eval["learned"]["train"];
  const auto& stay = eval["stay"]["train"];
  const double l = learned["tilt_error_deg"].get<double>() + learned["pan_error_deg"].get<double>();
  const double s = stay["tilt_error_deg"].get<double>() + stay["pan_error_deg"].get<double>();
  EXPECT_LT(l, s) << ReadFile(c.run_dir() + "/eval.md");
}

// (b) An actor started late gets the current weights within a second.
TEST(Distributed, LateActorGetsTheCurrentWeightsWithinASecond) {
  Cluster c(202, "dist_b");
  StatsWatch w(c.domain(), c.experiment());
  ASSERT_TRUE(w.ok());
  c.StartReplay();
  c.StartLearner(1000000);
  c.StartActor(0, 2);
  const std::vector<std::string> roles = {"replay", "learner", "actor-0"};
  ASSERT_TRUE(StatsWatch::WaitUntil([&] { return Stat(w, "learner", 0, "weights_version") >= 3; },
                                    seconds(90))) << Logs(c, roles);
  const double current = Stat(w, "learner", 0, "weights_version");
  c.StartActor(1, 2);
  ASSERT_TRUE(StatsWatch::WaitUntil([&] { return Stat(w, "actor", 1, "first_weights_s") >= 0; },
                                    seconds(30))) << Logs(c, {"actor-1"});
  EXPECT_LT(Stat(w, "actor", 1, "first_weights_s"), 1.0);
  EXPECT_GE(Stat(w, "actor", 1, "weights_version"), current);
}

// (c) Two experiments on one domain never see each other's chunks or stats.
TEST(Distributed, TwoExperimentsOnOneDomainStayApart) {
  Cluster x(203, "dist_cx"), y(203, "dist_cy");
  StatsWatch wx(x.domain(), x.experiment()), wy(y.domain(), y.experiment());
  ASSERT_TRUE(wx.ok() && wy.ok());
  x.StartReplay();
  y.StartReplay();
  x.StartActor(0, 2);
  y.StartActor(1, 2, {"--num-envs", "3"});
  ASSERT_TRUE(StatsWatch::WaitUntil([&] {
    return Stat(wx, "replay", 0, "chunks_stored", 0) >= 20 && Stat(wy, "replay", 0, "chunks_stored", 0) >= 20;
  }, seconds(60))) << Logs(x, {"replay", "actor-0"}) << Logs(y, {"replay", "actor-1"});
  EXPECT_FALSE(wx.Get("actor", 1).has_value()) << "experiment x sees y's actor";
  EXPECT_FALSE(wy.Get("actor", 0).has_value()) << "experiment y sees x's actor";

  StopActor(x, 0);
  StopActor(y, 1);
  const double wrote_x = x.ActorFinal(0).at("chunks_written");
  const double wrote_y = y.ActorFinal(1).at("chunks_written");
  auto taken = [](const StatsWatch& w) {
    return Stat(w, "replay", 0, "chunks_stored", 0) + Stat(w, "replay", 0, "chunks_rejected", 0);
  };
  StatsWatch::WaitUntil([&] { return taken(wx) >= wrote_x && taken(wy) >= wrote_y; }, seconds(10));
  EXPECT_EQ(taken(wx), wrote_x);
  EXPECT_EQ(taken(wy), wrote_y);
  EXPECT_NE(wrote_x, wrote_y);  // different env counts: a mix-up could not go unnoticed
}

// (d) Hostile messages are rejected and counted while training goes on.
TEST(Distributed, HostileMessagesAreRejectedAndCountedWhileTrainingGoesOn) {
  Cluster c(204, "dist_d");
  StatsWatch w(c.domain(), c.experiment());
  ASSERT_TRUE(w.ok());
  c.StartReplay();
  c.StartLearner(1000000);
  c.StartActor(0, 1);
  const std::vector<std::string> roles = {"replay", "learner", "actor-0"};
  ASSERT_TRUE(StatsWatch::WaitUntil([&] { return Stat(w, "learner", 0, "updates") >= 20; }, seconds(90)))
      << Logs(c, roles);
  const double updates_before = Stat(w, "learner", 0, "updates");
  const double stored_before = Stat(w, "replay", 0, "chunks_stored");

  const int n = 5;
  auto rogue = StartProgram({CAMRL_ROGUE_BIN, std::to_string(c.domain()), c.experiment(), std::to_string(n)},
                            c.log("rogue"));
  ASSERT_TRUE(rogue->WaitFor(seconds(40)));
  ASSERT_EQ(rogue->exit_code(), 0) << ReadFile(c.log("rogue"));

  EXPECT_TRUE(StatsWatch::WaitUntil([&] {
    return Stat(w, "replay", 0, "rejected_frame_size", 0) >= n &&
           Stat(w, "replay", 0, "rejected_non_finite", 0) >= n &&
           Stat(w, "replay", 0, "rejected_action_range", 0) >= n;
  }, seconds(10))) << Logs(c, {"replay"});
  EXPECT_EQ(Stat(w, "replay", 0, "chunks_rejected"), 3 * n);
  EXPECT_TRUE(StatsWatch::WaitUntil([&] { return Stat(w, "actor", 0, "weights_rejected", 0) >= 1; },
                                    seconds(10))) << Logs(c, {"actor-0"});

  // Training goes on: more updates, more chunks stored, newer weights still accepted.
  const double version_after_rogue = Stat(w, "actor", 0, "weights_version");
  EXPECT_TRUE(StatsWatch::WaitUntil([&] {
    return Stat(w, "learner", 0, "updates") > updates_before + 20 &&
           Stat(w, "replay", 0, "chunks_stored") > stored_before &&
           Stat(w, "actor", 0, "weights_version") > version_after_rogue;
  }, seconds(60))) << Logs(c, roles);
  EXPECT_TRUE(c.replay()->running());
  EXPECT_TRUE(c.learner()->running());
  EXPECT_TRUE(c.actor(0)->running());
}

// (e) replay.flow_counts_staged across processes: two actors of two envs each outrun the
// learner that the samples-per-insert limit ties to them, and each waits for its previous
// chunk's acknowledgement before it asks the flow, so the replay's staging queue stays a
// few chunks long: 3 at most in 4 runs here. Without the option it reached 13-22 chunks in
// 4 runs of this test, and 15-17 with only the replay's half (the actors not waiting for
// acks): both fail it. (In full-length runs it creeps toward the low watermark, 128.)
TEST(Distributed, FlowCountingStagedKeepsTheReplaysStagingShortAcrossProcesses) {
  Cluster c(226, "dist_flow", TestConfig("tiny_flow.pbtxt"));
  StatsWatch w(c.domain(), c.experiment());
  ASSERT_TRUE(w.ok());
  c.StartReplay();
  c.StartLearner(1200);
  c.StartActor(0, 2);
  c.StartActor(1, 2);
  const std::vector<std::string> roles = {"replay", "learner", "actor-0", "actor-1"};
  ASSERT_TRUE(StatsWatch::WaitUntil([&] { return Stat(w, "learner", 0, "updates", 0) >= 1100; }, seconds(150)))
      << "the learner is too slow\n" << Logs(c, roles);
  const double max_staged = Stat(w, "replay", 0, "max_staged");
  const double blocked = Stat(w, "actor", 0, "flow_blocked_s", 0) + Stat(w, "actor", 1, "flow_blocked_s", 0);
  const double bypassed = Stat(w, "actor", 0, "flow_bypassed", 0) + Stat(w, "actor", 1, "flow_bypassed", 0);
  std::printf("max staged %g chunks, flow blocked %.1f s, bypassed %g\n", max_staged, blocked, bypassed);
  // The actors were held back (else the test shows nothing), and yet the queue stayed short.
  EXPECT_GT(blocked, 0.5) << "the actors never waited for the flow";
  EXPECT_GE(max_staged, 1);
  EXPECT_LE(max_staged, 8) << "flow bypassed " << bypassed << " times\n" << Logs(c, roles);
  const double inserted = Stat(w, "replay", 0, "transitions_inserted", 0);
  const double updates = Stat(w, "learner", 0, "updates", 0);
  // min size 300 + one transition per update + the error buffer's 20, with room for stats
  // sampled up to a second apart.
  EXPECT_LT(inserted, 300 + updates + 20 + 200)
      << "inserted " << inserted << " for " << updates << " updates: the limiter did not hold the actors";
}

}  // namespace
}  // namespace camrl::tests
