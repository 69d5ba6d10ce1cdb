// The actor loop over the in-process ports against a real replay server, no DDS: a stop
// that arrives while the actor is held at the flow gate (the learner not sampling) ends
// every thread, and every chunk the actor wrote is in the table.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "actor/actor.h"
#include "actor/inproc_ports.h"
#include "common/config/config.h"
#include "common/env/test_env_data.h"
#include "common/transport/inproc_hub.h"
#include "replay/inproc_ports.h"
#include "replay/replay_server.h"

namespace camrl::actor {
namespace {

using std::chrono::milliseconds;

double Get(const replay::StatValues& v, const std::string& name) {
  for (const auto& [n, x] : v) {
    if (n == name) return x;
  }
  ADD_FAILURE() << "no stat " << name;
  return -1;
}

// Without samples the replay's limiter admits 34 transitions (17 chunks of 2).
ExperimentConfig LoopConfig() {
  StatusOr<ExperimentConfig> c = config::ParseConfig(
      "name: \"loop\" data { synthetic: true } env { kind: \"dcs\" reward: \"hint\" }\n"
      "replay { capacity: 1000 min_size_to_sample: 32 samples_per_insert: 32 error_buffer: 64 chunk_length: 2 }\n"
      "learner { batch: 32 }\n"
      "actor { num_envs: 2 act_before_weights: true seed: 5 }\n",
      "test");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return *c;
}

ActorOptions LoopOptions(const ExperimentConfig& config) {
  StatusOr<ActorOptions> o = ActorOptionsFromConfig(config, 0, 1, 0);
  EXPECT_TRUE(o.ok()) << o.status().ToString();
  o->quiet = true;
  o->wait_for_global_step_s = 0;  // no learner or replay stats to wait for
  o->stats_every_s = 0.05;
  return *o;
}

TEST(ActorLoopInproc, AStopWhileTheActorIsHeldAtTheFlowGateEndsEveryThreadAndLosesNoChunk) {
  const ExperimentConfig config = LoopConfig();
  transport::InprocHub hub;
  replay::InprocReplayPorts replay_ports(&hub);
  replay::ReplayServerOptions ro;
  ro.staging_chunks = 8;
  auto server = replay::ReplayServer::Create(config, ro, replay_ports.ports());
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  std::atomic<bool> no_signal{false};
  Status replay_status, actor_status;
  std::thread replay([&] { replay_status = (*server)->Run(&no_signal); });

  const ActorOptions options = LoopOptions(config);
  ActorSummary summary;
  std::thread actor([&] {
    InprocActorPorts ports(&hub, options.id, 0);
    actor_status = RunActor(options, env::testing::MakeTestEnvData(2), ports.ports(), &no_signal, &summary);
  });

  // The limiter's budget is used up and the actor waits at the gate.
  for (int i = 0; i < 1000 && Get((*server)->Stats(), "transitions_inserted") < 34; ++i) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  ASSERT_EQ(Get((*server)->Stats(), "transitions_inserted"), 34);
  // The flow thread publishes "not accepting" a moment after the budget is spent.
  for (int i = 0; i < 1000 && Get((*server)->Stats(), "flow_accepting") != 0; ++i) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  EXPECT_EQ(Get((*server)->Stats(), "flow_accepting"), 0);

  hub.RequestStop("test");  // what the learner's link does at the end of a run
  actor.join();             // would hang if a blocked thread missed the stop
  replay.join();
  EXPECT_TRUE(actor_status.ok()) << actor_status.ToString();
  EXPECT_TRUE(replay_status.ok()) << replay_status.ToString();
  const replay::StatValues v = (*server)->Stats();
  EXPECT_GE(summary.chunks_written, 17u);
  EXPECT_EQ(Get(v, "chunks_received"), static_cast<double>(summary.chunks_written));
  EXPECT_EQ(Get(v, "chunks_stored"), static_cast<double>(summary.chunks_written));
  EXPECT_EQ(Get(v, "chunks_discarded_at_stop"), 0);
  EXPECT_EQ(hub.writers(), 0);
  // The actor's final stats are on the hub.
  bool found = false;
  for (const auto& r : hub.LatestStats()) {
    if (r.role != "actor") continue;
    found = true;
    EXPECT_EQ(r.Get("final"), 1.0);
    EXPECT_EQ(r.Get("chunks_written"), static_cast<double>(summary.chunks_written));
    // Held at the gate, or, when the flow state came late on a loaded machine, by the full
    // staging queue's bound: a stop must end the actor either way.
    EXPECT_TRUE(r.Get("flow_blocked_s") > 0.0 || Get(v, "staging_full_waits") > 0)
        << "flow_blocked_s " << r.Get("flow_blocked_s") << ", staging_full_waits " << Get(v, "staging_full_waits");
  }
  EXPECT_TRUE(found);
}

TEST(ActorLoopInproc, AnActorWaitingForAReplayThatNeverCameStopsCleanly) {
  const ExperimentConfig config = LoopConfig();
  transport::InprocHub hub;
  const ActorOptions options = LoopOptions(config);
  ActorSummary summary;
  Status status;
  std::atomic<bool> signal{false};
  std::thread actor([&] {
    InprocActorPorts ports(&hub, options.id, 0);
    status = RunActor(options, env::testing::MakeTestEnvData(2), ports.ports(), &signal, &summary);
  });
  std::this_thread::sleep_for(milliseconds(20));
  signal = true;  // as SIGTERM sets it
  actor.join();
  EXPECT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(summary.chunks_written, 0u);
  EXPECT_EQ(summary.env_steps, 0u);
}

TEST(ActorLoopInproc, UnwiredPortsAreAnErrorNotACrash) {
  const ExperimentConfig config = LoopConfig();
  std::atomic<bool> stop{true};
  Status s = RunActor(LoopOptions(config), env::testing::MakeTestEnvData(1), ActorPorts{}, &stop, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
}

}  // namespace
}  // namespace camrl::actor
