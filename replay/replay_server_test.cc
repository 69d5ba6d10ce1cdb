// The replay server through the in-process ports, no DDS: the actor's side is the in-process
// chunk sink and flow gate (what `camrl actor`'s loop uses), the learner's the in-process
// batch source. Each case pins down one hand-off the multi-process tests reach only by
// chance: a stalled sampler, a full staging queue, the flow admission, and a stop while
// every thread is blocked.
#include "replay/replay_server.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "actor/inproc_ports.h"
#include "common/config/config.h"
#include "common/transport/inproc_hub.h"
#include "learner/inproc_link.h"
#include "replay/inproc_ports.h"

namespace camrl::replay {
namespace {

using std::chrono::milliseconds;
using transport::TrajectoryChunk;

constexpr int kSteps = 2;  // replay.chunk_length

double Get(const StatValues& v, const std::string& name) {
  for (const auto& [n, x] : v) {
    if (n == name) return x;
  }
  ADD_FAILURE() << "no stat " << name;
  return -1;
}

TrajectoryChunk Valid(std::uint8_t fill) {
  TrajectoryChunk c;
  c.frames.assign((kSteps + 1) * kFrameBytes, fill);
  c.actions.assign(kSteps, 2);
  c.rewards.assign(kSteps, 0.5f);
  c.errors.assign(kSteps, 0.25f);
  c.terminals.assign(kSteps, 0);
  return c;
}

// Without samples the limiter admits min_size + error_buffer / samples_per_insert = 34
// transitions (17 chunks); each batch of 32 admits one more transition.
ExperimentConfig StallConfig() {
  StatusOr<ExperimentConfig> c = config::ParseConfig(
      "name: \"inproc\" data { synthetic: true } env { kind: \"dcs\" }\n"
      "replay { capacity: 1000 min_size_to_sample: 32 samples_per_insert: 32 error_buffer: 64 chunk_length: 2 "
      "stats_every_s: 0.05 }\n"
      "learner { batch: 32 }\n",
      "test");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return *c;
}

// Polls `done` until it holds; false after 5 s (the assertion is on the state, not on the
// time: a healthy run gets there in milliseconds).
bool Eventually(const std::function<bool()>& done) {
  for (int i = 0; i < 1000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return done();
}

// A replay server on a hub, running on its own thread until Stop().
class Replay {
 public:
  Replay(transport::InprocHub* hub, const ReplayServerOptions& options) : ports_(hub) {
    auto s = ReplayServer::Create(StallConfig(), options, ports_.ports());
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    if (!s.ok()) return;
    server_ = std::move(*s);
    thread_ = std::thread([this] { status_ = server_->Run(&stop_); });
  }
  ~Replay() { Stop(); }
  Status Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return status_;
  }
  StatValues Stats() const { return server_->Stats(); }
  bool ok() const { return server_ != nullptr; }

 private:
  InprocReplayPorts ports_;
  std::unique_ptr<ReplayServer> server_;
  std::atomic<bool> stop_{false};
  Status status_;
  std::thread thread_;
};

TEST(ReplayServerInproc, AStalledSamplerLeavesTheReplayAcceptingUpToItsLimitsAndLosesNothing) {
  transport::InprocHub hub;
  ReplayServerOptions options;
  options.staging_chunks = 8;  // low watermark 2
  Replay replay(&hub, options);
  ASSERT_TRUE(replay.ok());
  auto actor = std::make_unique<actor::InprocActorPorts>(&hub, 3, 0);
  ASSERT_TRUE(actor->ports().chunks->WaitForReader(milliseconds(1000)));

  // No learner: the actor writes until the flow gate holds it for good (it may say "wait"
  // for a moment while a chunk is being inserted). Each write waits until the replay has
  // taken it, as the actor loop does with replay.flow_counts_staged, so the actor is not
  // further ahead than the flow state can see.
  std::atomic<bool> cancel{false};
  int written = 0;
  bool lagged = false;
  while (written < 100) {
    if (!actor->ports().flow->WaitUntilAccepting(milliseconds(20))) {
      if (Get(replay.Stats(), "transitions_inserted") == 34) break;
      continue;
    }
    TrajectoryChunk c = Valid(static_cast<std::uint8_t>(written));
    ASSERT_TRUE(actor->ports().chunks->Write(&c, &cancel).ok());
    ++written;
    if (!actor->ports().chunks->Flush(milliseconds(1000)).ok()) {
      // On a loaded machine the flow thread can publish "not accepting" only after the
      // staging queue is full: then the queue's bound holds the writer, and the gate must
      // close all the same.
      lagged = true;
      break;
    }
  }
  ASSERT_LT(written, 100) << "the flow gate never held the actor";
  if (lagged) {
    ASSERT_TRUE(Eventually([&] { return !actor->ports().flow->WaitUntilAccepting(milliseconds(1)); }))
        << "the staging queue is full and the flow gate still admits";
  }
  ASSERT_TRUE(Eventually([&] { return Get(replay.Stats(), "chunks_received") == written; }));
  ASSERT_TRUE(Eventually([&] { return Get(replay.Stats(), "transitions_inserted") == 34; }));
  StatValues v = replay.Stats();
  EXPECT_EQ(Get(v, "chunks_received"), written);
  EXPECT_EQ(Get(v, "chunks_stored"), 17);  // the limiter's bound, all of it taken
  EXPECT_EQ(Get(v, "chunks_stored") + Get(v, "chunks_staged"), written);
  // The gate is advisory: until the flow thread has published "not accepting", a writer
  // passes it, so what is staged may go past the low watermark; the staging queue's bound
  // is what holds.
  // When the gate lagged, staged also counts the chunk the inserter holds at the limiter
  // and the one the source is blocked pushing into the full queue.
  EXPECT_LE(Get(v, "chunks_staged"), lagged ? 10 : 8);
  EXPECT_EQ(Get(v, "flow_accepting"), 0);
  EXPECT_FALSE(actor->ports().flow->WaitUntilAccepting(milliseconds(1)));

  // The stop inserts what is staged without the limiter: every chunk written is stored.
  if (!lagged) {
    ASSERT_TRUE(actor->ports().chunks->Flush(milliseconds(1000)).ok());
  }
  actor.reset();  // the actor leaves, so the drain does not wait for it
  ASSERT_TRUE(replay.Stop().ok());
  v = replay.Stats();
  EXPECT_EQ(Get(v, "chunks_stored"), written);
  EXPECT_EQ(Get(v, "ledger_stored"), written);
  EXPECT_EQ(Get(v, "chunks_discarded_at_stop"), 0);
  EXPECT_EQ(Get(v, "chunks_lost_since_snapshot"), 0);
}

TEST(ReplayServerInproc, AFullStagingQueuePushesBackToTheActorAndLosesNoChunk) {
  transport::InprocHubOptions ho;
  ho.chunk_queue = 2;
  transport::InprocHub hub(ho);
  ReplayServerOptions options;
  options.staging_chunks = 4;  // low watermark 1
  Replay replay(&hub, options);
  ASSERT_TRUE(replay.ok());
  actor::InprocActorPorts actor(&hub, 0, 0);
  ASSERT_TRUE(actor.ports().chunks->WaitForReader(milliseconds(1000)));

  // An actor that does not look at the flow gate (a late reaction, as over a network): the
  // limiter stops inserting after 17 chunks, staging fills, the source blocks on it, the
  // hub's queue fills, and the actor's writes block.
  constexpr int kChunks = 30;  // more than 17 + staging + the hub's queue
  std::atomic<bool> cancel{false};
  std::atomic<int> written{0};
  std::thread writer([&] {
    for (int i = 0; i < kChunks; ++i) {
      TrajectoryChunk c = Valid(static_cast<std::uint8_t>(i));
      if (!actor.ports().chunks->Write(&c, &cancel).ok()) return;
      ++written;
    }
  });
  ASSERT_TRUE(Eventually([&] { return actor.ports().chunks->counters().write_timeouts > 0; }))
      << "the actor's writes never blocked";
  StatValues v = replay.Stats();
  EXPECT_EQ(Get(v, "chunks_stored"), 17);
  EXPECT_GE(Get(v, "staging_full_waits"), 1);
  EXPECT_LT(written.load(), kChunks);
  // And the gate tells a well-behaved actor to wait.
  EXPECT_FALSE(actor.ports().flow->WaitUntilAccepting(milliseconds(1)));
  EXPECT_GT(actor.ports().flow->counters().blocked_ns, 0u);

  // The learner samples: each batch admits another transition, so everything goes in.
  learner::InprocBatchSource source(&hub, 0, 32, 1, 0);
  transport::SampleBatch batch;
  std::atomic<bool> no_cancel{false};
  int batches = 0;
  while (Get(replay.Stats(), "chunks_stored") < kChunks && batches < 1000) {
    Status s = source.Next(&batch, milliseconds(1000), &no_cancel);
    ASSERT_TRUE(s.ok()) << s.ToString();
    ++batches;
  }
  writer.join();
  EXPECT_EQ(written.load(), kChunks);
  ASSERT_TRUE(actor.ports().chunks->Flush(milliseconds(1000)).ok());
  v = replay.Stats();
  EXPECT_EQ(Get(v, "chunks_received"), kChunks);
  EXPECT_EQ(Get(v, "chunks_stored"), kChunks);
  EXPECT_EQ(Get(v, "chunks_missing"), 0);
  EXPECT_EQ(Get(v, "chunks_rejected"), 0);
  EXPECT_EQ(batch.batch_size, 32u);
}

TEST(ReplayServerInproc, TheFlowStateFollowsAdmissionAndSaysNotAcceptingAtStop) {
  transport::InprocHub hub;
  ReplayServerOptions options;
  options.staging_chunks = 8;
  options.flow_heartbeat = milliseconds(10);
  auto replay = std::make_unique<Replay>(&hub, options);
  ASSERT_TRUE(replay->ok());
  ASSERT_TRUE(Eventually([&] { return hub.NewestFlow().has_value(); }));
  transport::FlowState first = *hub.NewestFlow();
  EXPECT_TRUE(first.accepting);
  EXPECT_EQ(first.staging_capacity, 8u);
  EXPECT_EQ(first.inserted_total, 0u);

  // Heartbeats while nothing changes: the sequence keeps counting.
  ASSERT_TRUE(Eventually([&] { return hub.NewestFlow()->sequence >= first.sequence + 3; }));

  // Fill the limiter's budget directly through the hub's queue: the state turns to "not
  // accepting" with the inserted count in it.
  for (int i = 0; i < 18; ++i) {
    TrajectoryChunk c = Valid(1);
    c.actor_id = 5;
    c.sequence = static_cast<std::uint64_t>(i);
    ASSERT_TRUE(hub.chunks().Push(&c));
  }
  ASSERT_TRUE(Eventually([&] {
    auto f = hub.NewestFlow();
    return !f->accepting && f->inserted_total == 34;
  }));
  const std::uint64_t published = hub.NewestFlow()->sequence + 1;
  EXPECT_GE(Get(replay->Stats(), "flow_published"), published);

  ASSERT_TRUE(replay->Stop().ok());
  EXPECT_FALSE(hub.NewestFlow()->accepting);
  EXPECT_EQ(Get(replay->Stats(), "flow_published"), static_cast<double>(hub.NewestFlow()->sequence + 1));
  EXPECT_EQ(Get(replay->Stats(), "chunks_stored"), 18);  // the staged one went in at the stop
}

}  // namespace
}  // namespace camrl::replay
