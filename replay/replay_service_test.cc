// The replay service in one process with an actor and a learner on loopback: valid chunks
// are stored, hostile ones rejected by reason and survived, the learner's samples come back,
// the counts add up and a stop on the control topic ends Run().
#include "replay/replay_service.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <thread>

#include "common/config/config.h"
#include "common/transport/chunk_channel.h"
#include "common/transport/control_channel.h"
#include "common/transport/sample_channel.h"
#include "common/transport/stats_channel.h"

namespace camrl::replay {
namespace {

using std::chrono::milliseconds;
using namespace camrl::transport;

double Get(const std::vector<std::pair<std::string, double>>& v, const std::string& name) {
  for (const auto& [n, x] : v) {
    if (n == name) return x;
  }
  ADD_FAILURE() << "no stat " << name;
  return -1;
}

TrajectoryChunk Valid(int n, std::uint8_t fill) {
  TrajectoryChunk c;
  c.frames.assign((n + 1) * kFrameBytes, fill);
  c.actions.assign(n, 2);
  c.rewards.assign(n, 0.5f);
  c.errors.assign(n, 0.25f);
  c.terminals.assign(n, 0);
  return c;
}

TEST(ReplayServiceTest, StoresValidChunksRejectsHostileOnesAndServesSamples) {
  auto cfg = config::ParseConfig(
      "name: \"svc-" + std::to_string(getpid()) + "\"\ndomain_id: " + std::to_string(100 + getpid() % 120) +
          "\ndata { synthetic: true }\n"
          "replay { capacity: 1000 min_size_to_sample: 100 samples_per_insert: 2 error_buffer: 200 "
          "chunk_length: 10 stats_every_s: 0.1 }\n",
      "test");
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  auto service = ReplayService::Create(*cfg);
  ASSERT_TRUE(service.ok()) << service.status().ToString();
  std::atomic<bool> stop{false};
  Status run_status;
  std::thread runner([&] { run_status = (*service)->Run(&stop); });

  auto p = Participant::Create(cfg->domain_id(), cfg->name());
  ASSERT_TRUE(p.ok());
  ChunkWriterOptions wo;
  wo.actor_id = 1;
  auto writer = ChunkWriter::Create(*p, wo);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->WaitForReader(milliseconds(5000)));

  // 20 valid chunks (200 transitions) and four hostile ones.
  for (int i = 0; i < 20; ++i) {
    TrajectoryChunk c = Valid(10, static_cast<std::uint8_t>(i));
    ASSERT_TRUE((*writer)->Write(&c).ok());
    if (i == 5) {
      TrajectoryChunk bad = Valid(10, 0);
      bad.frames.resize(10 * kFrameBytes);  // K frames, not K + 1
      ASSERT_TRUE((*writer)->Write(&bad).ok());
      bad = Valid(10, 0);
      bad.rewards[4] = std::nanf("");
      ASSERT_TRUE((*writer)->Write(&bad).ok());
      bad = Valid(10, 0);
      bad.actions[0] = 7;  // DCS has 5 actions
      ASSERT_TRUE((*writer)->Write(&bad).ok());
      bad = Valid(10, 0);
      bad.action_dim = 3;
      bad.continuous_actions.assign(30, 0.f);
      ASSERT_TRUE((*writer)->Write(&bad).ok());
    }
  }

  SampleClientOptions so;
  so.learner_id = 0;
  so.batch_size = 32;
  auto client = SampleClient::Create(*p, so);
  ASSERT_TRUE(client.ok());
  ASSERT_TRUE((*client)->WaitForServer(milliseconds(5000)).ok());
  SampleBatch b;
  // spi 2 over 200 inserted: 400 + error buffer 200 - 2*100... at least 6 batches of 32.
  for (int i = 0; i < 6; ++i) {
    Status s = (*client)->Next(&b, milliseconds(5000));
    ASSERT_TRUE(s.ok()) << s.ToString();
    EXPECT_EQ(b.batch_size, 32u);
    EXPECT_EQ(b.actions[0], 2);
    EXPECT_EQ(b.rewards[0], 0.5f);
    EXPECT_GE(b.replay_size, 100u);
  }

  auto stats_sub = StatsSubscriber::Create(*p);
  ASSERT_TRUE(stats_sub.ok());
  std::optional<RoleStats> st;
  for (int i = 0; i < 100; ++i) {
    st = (*stats_sub)->Latest("replay", 0);
    if (st && st->Get("chunks_received") == 24) break;
    std::this_thread::sleep_for(milliseconds(50));
  }
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->Get("chunks_received"), 24);
  EXPECT_EQ(st->Get("chunks_stored"), 20);
  EXPECT_EQ(st->Get("chunks_rejected"), 4);
  EXPECT_EQ(st->Get("chunks_missing"), 0);
  EXPECT_EQ(st->Get("rejected_frame_size"), 1);
  EXPECT_EQ(st->Get("rejected_non_finite"), 1);
  EXPECT_EQ(st->Get("rejected_action_range"), 1);
  EXPECT_EQ(st->Get("rejected_action_kind"), 1);
  EXPECT_EQ(st->Get("size"), 200);

  auto control = ControlChannel::Create(*p);
  ASSERT_TRUE(control.ok());
  ASSERT_TRUE((*control)->RequestStop("test done").ok());
  runner.join();
  EXPECT_TRUE(run_status.ok()) << run_status.ToString();
  const auto final_stats = (*service)->Stats();
  EXPECT_EQ(Get(final_stats, "chunks_stored") + Get(final_stats, "chunks_rejected"),
            Get(final_stats, "chunks_received"));
}

TEST(ReplayServiceTest, SnapshotSurvivesRestart) {
  const std::string snap = ::testing::TempDir() + "/replay-snap-" + std::to_string(getpid());
  std::remove(snap.c_str());
  const std::string text = "name: \"snap-" + std::to_string(getpid()) + "\"\ndomain_id: " +
                           std::to_string(100 + getpid() % 120) +
                           "\ndata { synthetic: true }\nreplay { capacity: 500 min_size_to_sample: 100 "
                           "snapshot_path: \"" + snap + "\" }\n";
  auto cfg = config::ParseConfig(text, "test");
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  {
    auto service = ReplayService::Create(*cfg);
    ASSERT_TRUE(service.ok()) << service.status().ToString();
    std::atomic<bool> stop{false};
    std::thread runner([&] { EXPECT_TRUE((*service)->Run(&stop).ok()); });
    auto p = Participant::Create(cfg->domain_id(), cfg->name());
    ASSERT_TRUE(p.ok());
    auto writer = ChunkWriter::Create(*p, {});
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE((*writer)->WaitForReader(milliseconds(5000)));
    for (int i = 0; i < 7; ++i) {
      TrajectoryChunk c = Valid(10, static_cast<std::uint8_t>(i));
      ASSERT_TRUE((*writer)->Write(&c).ok());
    }
    ASSERT_TRUE((*writer)->Flush(milliseconds(5000)).ok());
    for (int i = 0; i < 100 && Get((*service)->Stats(), "chunks_stored") < 7; ++i) std::this_thread::sleep_for(milliseconds(20));
    stop = true;
    runner.join();
  }
  auto again = ReplayService::Create(*cfg);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(Get((*again)->Stats(), "size"), 70);
  EXPECT_EQ(Get((*again)->Stats(), "transitions_inserted"), 70);
  std::remove(snap.c_str());
}

}  // namespace
}  // namespace camrl::replay
