// The replay service in one process with an actor and a learner on loopback: valid chunks
// are stored, hostile ones rejected by reason and survived, the learner's samples come back,
// the counts add up and a stop on the control topic ends Run(). The paper protocol
// (samples_per_insert 32) with actors far faster than the learner once deadlocked the
// service (a full chunk reader stalled Cyclone's single delivery thread, so sample
// requests and stop never arrived); the last two tests reproduce that scenario.
#include "replay/replay_service.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <cstdio>
#include <thread>

#include "common/transport/flow_channel.h"

#include "common/config/config.h"
#include "common/transport/chunk_channel.h"
#include "common/transport/control_channel.h"
#include "common/transport/sample_channel.h"
#include "common/transport/stats_channel.h"
#include "replay/rate_limiter.h"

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

// A service test's config: synthetic data, experiment "<tag>-<pid>" on domain
// 100 + (pid + salt) % 120 (tests of one binary pass different salts), then `rest`.
StatusOr<ExperimentConfig> ServiceConfig(const std::string& tag, int salt, const std::string& rest) {
  return config::ParseConfig("name: \"" + tag + "-" + std::to_string(getpid()) + "\"\ndomain_id: " +
                                 std::to_string(100 + (getpid() + salt) % 120) + "\ndata { synthetic: true }\n" +
                                 rest,
                             "test");
}

TEST(ReplayServiceTest, StoresValidChunksRejectsHostileOnesAndServesSamples) {
  auto cfg = ServiceConfig("svc", 0,
                           "replay { capacity: 1000 min_size_to_sample: 100 samples_per_insert: 2 error_buffer: 200 "
                           "chunk_length: 10 stats_every_s: 0.1 }\n");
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
    if (st && st->Get("chunks_received") == 24 && st->Get("chunks_stored") == 20) break;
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
  auto cfg = ServiceConfig("snap", 0, "replay { capacity: 500 min_size_to_sample: 100 snapshot_path: \"" + snap + "\" }\n");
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

// Paper protocol: samples_per_insert 32, a small min size, the smallest error buffer the
// limiter accepts (max(32 * K, batch) = 320), on a domain of its own.
ExperimentConfig PaperProtocolConfig(const std::string& tag) {
  auto cfg = ServiceConfig(tag, 61,
                           "replay { capacity: 100000 min_size_to_sample: 40 samples_per_insert: 32 error_buffer: 320 "
                           "chunk_length: 10 stats_every_s: 0.1 }\nlearner { batch: 32 }\n");
  EXPECT_TRUE(cfg.ok()) << cfg.status().ToString();
  return *cfg;
}

// Waits until the service's counters satisfy `done`.
bool WaitForStats(const ReplayService& service,
                  const std::function<bool(const std::vector<std::pair<std::string, double>>&)>& done) {
  for (int i = 0; i < 500; ++i) {
    if (done(service.Stats())) return true;
    std::this_thread::sleep_for(milliseconds(20));
  }
  return false;
}

// The periodic status line keeps the staging queue's history in the log: what is in the
// table, and the largest queue since the previous line.
TEST(ReplayServiceTest, StatusLinesReportTheTableAndTheStagingQueue) {
  auto cfg = ServiceConfig("status", 17,
                           "replay { capacity: 1000 min_size_to_sample: 100 samples_per_insert: 0 chunk_length: 10 "
                           "stats_every_s: 0.1 }\n");
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  ReplayServiceOptions options;
  options.status_every = milliseconds(100);
  auto service = ReplayService::Create(*cfg, options);
  ASSERT_TRUE(service.ok()) << service.status().ToString();
  std::atomic<bool> stop{false};
  testing::internal::CaptureStdout();
  std::thread runner([&] { EXPECT_TRUE((*service)->Run(&stop).ok()); });
  auto p = Participant::Create(cfg->domain_id(), cfg->name());
  ASSERT_TRUE(p.ok());
  auto writer = ChunkWriter::Create(*p, ChunkWriterOptions{});
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->WaitForReader(milliseconds(5000)));
  for (int i = 0; i < 5; ++i) {
    TrajectoryChunk c = Valid(10, static_cast<std::uint8_t>(i));
    ASSERT_TRUE((*writer)->Write(&c).ok());
  }
  ASSERT_TRUE(WaitForStats(**service, [](const auto& v) { return Get(v, "transitions_inserted") == 50; }));
  std::this_thread::sleep_for(milliseconds(350));  // at least two status lines after that
  writer->reset();  // no writer matched: the stop does not wait out the drain timeout
  stop = true;
  runner.join();
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("table 50/1000, inserted 50, sampled 0, staged 0 (at most "), std::string::npos) << out;
  EXPECT_NE(out.find(" in the run), longest flow gap "), std::string::npos) << out;
  // A later window saw no chunk at all, and says so, while the run's largest stays.
  EXPECT_NE(out.find("staged 0 (at most 0 since the last line, "), std::string::npos) << out;
}

// The peer process of the next test (skipped unless started by it): an actor that ignores
// flow control and writes 150 chunks at once, far more than the chunk reader's 64-chunk
// history plus the 5 chunks the limiter admits before sampling, and a learner that needs
// 100 batches answered, then sends stop. It must be another process: in one process
// Cyclone delivers on the writer's own thread, and the deadlock lived in the receiving
// process's single delivery thread.
constexpr int kPeerChunks = 150;

TEST(ReplayServicePeer, DISABLED_FastActorAndLearner) {
  const char* name = std::getenv("CAMRL_TEST_PEER_NAME");
  const char* domain = std::getenv("CAMRL_TEST_PEER_DOMAIN");
  if (name == nullptr || domain == nullptr) GTEST_SKIP() << "started only by FastActorsDoNotStarveSampleRequestsOrStop";
  auto p = Participant::Create(static_cast<std::uint32_t>(std::atoi(domain)), name);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  ChunkWriterOptions wo;
  wo.actor_id = 3;
  auto writer = ChunkWriter::Create(*p, wo);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->WaitForReader(milliseconds(10000)));
  std::atomic<bool> actor_stop{false};
  std::atomic<int> written{0};
  std::thread actor([&] {
    for (int i = 0; i < kPeerChunks; ++i) {
      TrajectoryChunk c = Valid(10, static_cast<std::uint8_t>(i));
      if (!(*writer)->Write(&c, &actor_stop).ok()) return;
      ++written;
    }
  });
  SampleClientOptions so;
  so.batch_size = 32;
  auto client = SampleClient::Create(*p, so);
  ASSERT_TRUE(client.ok());
  Status ws = (*client)->WaitForServer(milliseconds(10000));
  SampleBatch b;
  int answered = 0;
  for (; ws.ok() && answered < 100; ++answered) {
    ws = (*client)->Next(&b, milliseconds(5000));
    if (!ws.ok()) break;
  }
  EXPECT_EQ(answered, 100) << ws.ToString();
  for (int i = 0; i < 500 && written.load() < kPeerChunks; ++i) std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(written.load(), kPeerChunks);
  actor_stop = true;
  actor.join();
  EXPECT_TRUE((*writer)->Flush(milliseconds(5000)).ok());
  auto control = ControlChannel::Create(*p);
  ASSERT_TRUE(control.ok());
  ASSERT_TRUE((*control)->RequestStop("peer done").ok());
  std::this_thread::sleep_for(milliseconds(300));  // let the stop reach the replay
}

// Runs the replay here and the peer above in a child process: sample requests and the stop
// must reach the replay although its chunk reader is flooded.
TEST(ReplayServiceTest, FastActorsDoNotStarveSampleRequestsOrStop) {
  const ExperimentConfig cfg = PaperProtocolConfig("hol");
  auto service = ReplayService::Create(cfg);
  ASSERT_TRUE(service.ok()) << service.status().ToString();
  std::atomic<bool> stop{false};
  std::atomic<bool> run_done{false};
  Status run_status;
  std::thread runner([&] {
    run_status = (*service)->Run(&stop);
    run_done = true;
  });

  const std::string domain = std::to_string(cfg.domain_id());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // exec at once: nothing of this process's DDS state is used
    setenv("CAMRL_TEST_PEER_NAME", cfg.name().c_str(), 1);
    setenv("CAMRL_TEST_PEER_DOMAIN", domain.c_str(), 1);
    execl("/proc/self/exe", "replay_service_test", "--gtest_filter=ReplayServicePeer.DISABLED_FastActorAndLearner",
          "--gtest_also_run_disabled_tests", static_cast<char*>(nullptr));
    _exit(127);
  }
  int wstatus = 0;
  bool exited = false;
  for (int i = 0; i < 600 && !exited; ++i) {  // 60 s
    exited = waitpid(child, &wstatus, WNOHANG) == child;
    if (!exited) std::this_thread::sleep_for(milliseconds(100));
  }
  if (!exited) {
    kill(child, SIGKILL);
    waitpid(child, &wstatus, 0);
  }
  EXPECT_TRUE(exited) << "peer hung";
  EXPECT_TRUE(exited && WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0) << "peer failed (see its output above)";
  for (int i = 0; i < 100 && !run_done.load(); ++i) std::this_thread::sleep_for(milliseconds(50));
  EXPECT_TRUE(run_done.load()) << "the peer's stop on the control topic did not end Run()";
  stop = true;
  runner.join();
  EXPECT_TRUE(run_status.ok()) << run_status.ToString();
  const auto v = (*service)->Stats();
  EXPECT_EQ(Get(v, "chunks_received"), kPeerChunks);
  EXPECT_EQ(Get(v, "staging_full_waits"), 0);
  EXPECT_EQ(Get(v, "chunks_missing"), 0);
  EXPECT_EQ(Get(v, "chunks_rejected"), 0);
  EXPECT_GE(Get(v, "chunks_stored"), 10);  // 3200 samples admit >= 100 transitions
  EXPECT_EQ(Get(v, "chunks_stored") + Get(v, "chunks_discarded_at_stop"), kPeerChunks);
  EXPECT_EQ(Get(v, "chunks_staged"), 0);
}

// Well-behaved actors wait on the flow topic before each write: they are paced to the
// learner, the staging queue never fills, every chunk written is received and accounted
// for, and the learner's requests are answered throughout.
TEST(ReplayServiceTest, FlowControlPacesActorsToTheLearner) {
  const ExperimentConfig cfg = PaperProtocolConfig("flow");
  ReplayServiceOptions options;
  options.staging_chunks = 256;  // low watermark 64
  auto service = ReplayService::Create(cfg, options);
  ASSERT_TRUE(service.ok()) << service.status().ToString();
  std::atomic<bool> stop{false};
  Status run_status;
  std::thread runner([&] { run_status = (*service)->Run(&stop); });

  auto p = Participant::Create(cfg.domain_id(), cfg.name());
  ASSERT_TRUE(p.ok());
  auto flow = FlowSubscriber::Create(*p);
  ASSERT_TRUE(flow.ok());
  ChunkWriterOptions wo;
  wo.actor_id = 4;
  auto writer = ChunkWriter::Create(*p, wo);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->WaitForReader(milliseconds(5000)));
  for (int i = 0; i < 250 && !(*flow)->Latest(); ++i) std::this_thread::sleep_for(milliseconds(20));
  ASSERT_TRUE((*flow)->Latest().has_value()) << "no flow state from the replay";
  EXPECT_EQ((*flow)->Latest()->staging_capacity, 256u);

  std::atomic<bool> actor_done{false};
  std::atomic<int> written{0};
  std::thread actor([&] {
    for (int i = 0; !actor_done.load(); ++i) {
      if (!(*flow)->WaitUntilAccepting(milliseconds(50))) continue;
      TrajectoryChunk c = Valid(10, static_cast<std::uint8_t>(i));
      if (!(*writer)->Write(&c, &actor_done).ok()) return;
      ++written;
    }
  });

  SampleClientOptions so;
  so.batch_size = 32;
  auto client = SampleClient::Create(*p, so);
  ASSERT_TRUE(client.ok());
  ASSERT_TRUE((*client)->WaitForServer(milliseconds(5000)).ok());
  SampleBatch b;
  for (int i = 0; i < 200; ++i) {
    Status s = (*client)->Next(&b, milliseconds(5000));
    ASSERT_TRUE(s.ok()) << "batch " << i << ": " << s.ToString();
  }
  actor_done = true;
  actor.join();
  ASSERT_TRUE((*writer)->Flush(milliseconds(5000)).ok());
  const int n = written.load();
  ASSERT_TRUE(WaitForStats(**service, [n](const auto& v) { return Get(v, "chunks_received") == n; }))
      << "written " << n << ", received " << Get((*service)->Stats(), "chunks_received");
  const auto v = (*service)->Stats();
  EXPECT_EQ(Get(v, "staging_full_waits"), 0);
  EXPECT_LT(Get(v, "max_staged"), 256);
  EXPECT_EQ(Get(v, "chunks_missing"), 0);
  EXPECT_EQ(Get(v, "chunks_stored") + Get(v, "chunks_rejected") + Get(v, "chunks_staged"), n);
  EXPECT_GE(Get(v, "chunks_stored"), 20);  // 6400 samples admit >= 200 transitions
  EXPECT_GT(Get(v, "flow_published"), 2);
  // The learner, not the actor, set the pace: the actor spent time held back by the flow.
  EXPECT_GT((*flow)->counters().waits, 0u);
  EXPECT_GT((*flow)->counters().blocked_ns, 0u);

  stop = true;
  runner.join();
  EXPECT_TRUE(run_status.ok()) << run_status.ToString();
  // The last flow state says "not accepting" (the replay takes nothing more).
  for (int i = 0; i < 100 && (*flow)->Latest()->accepting; ++i) std::this_thread::sleep_for(milliseconds(10));
  EXPECT_FALSE((*flow)->Latest()->accepting);
}

// With replay.flow_counts_staged, an actor with 4 envs, against a learner that takes 300
// batches, one every 2 ms (32 samples, one transition's worth): every 5 ms its 4 envs end a
// chunk of 10 steps at once, and it writes each when the flow says it may, as camrl actor
// does. Returns the replay's max_staged. Low watermark 64 chunks.
double MaxStagedWithAFastActorCountingStaged() {
  ExperimentConfig cfg = PaperProtocolConfig("fresh");
  cfg.mutable_replay()->set_flow_counts_staged(true);
  ReplayServiceOptions options;
  options.staging_chunks = 256;
  auto service = ReplayService::Create(cfg, options);
  EXPECT_TRUE(service.ok()) << service.status().ToString();
  if (!service.ok()) return -1;
  std::atomic<bool> stop{false};
  Status run_status;
  std::thread runner([&] { run_status = (*service)->Run(&stop); });
  auto p = Participant::Create(cfg.domain_id(), cfg.name());
  auto flow = FlowSubscriber::Create(*p);
  ChunkWriterOptions wo;
  wo.actor_id = 2;
  auto writer = ChunkWriter::Create(*p, wo);
  EXPECT_TRUE((*writer)->WaitForReader(milliseconds(5000)));
  for (int i = 0; i < 250 && !(*flow)->Latest(); ++i) std::this_thread::sleep_for(milliseconds(20));
  EXPECT_TRUE((*flow)->Latest().has_value()) << "no flow state from the replay";
  std::atomic<bool> actor_done{false};
  std::thread actor([&] {
    for (int i = 0; !actor_done.load(); ++i) {
      std::this_thread::sleep_for(milliseconds(5));  // 10 steps of the 4 envs (camrl: 10-50 ms)
      for (int e = 0; e < 4 && !actor_done.load(); ++e) {
        while (!actor_done.load() && !(*flow)->WaitUntilAccepting(milliseconds(50))) {
        }
        TrajectoryChunk c = Valid(10, static_cast<std::uint8_t>(4 * i + e));
        if (!(*writer)->Write(&c, &actor_done).ok()) return;
      }
    }
  });
  SampleClientOptions so;
  so.batch_size = 32;
  auto client = SampleClient::Create(*p, so);
  EXPECT_TRUE((*client)->WaitForServer(milliseconds(5000)).ok());
  SampleBatch b;
  for (int i = 0; i < 300; ++i) {
    Status st = (*client)->Next(&b, milliseconds(5000));
    EXPECT_TRUE(st.ok()) << "batch " << i << ": " << st.ToString();
    if (!st.ok()) break;
    std::this_thread::sleep_for(milliseconds(2));  // an update: the learner sets the pace
  }
  actor_done = true;
  actor.join();
  const double max_staged = Get((*service)->Stats(), "max_staged");
  stop = true;
  runner.join();
  EXPECT_TRUE(run_status.ok()) << run_status.ToString();
  return max_staged;
}

// The flow's rule at the moment that builds a backlog: a sample has made room for one
// chunk, and chunks are staged that the inserter has not yet moved into the table. By
// default the flow then admits one more (an actor with several envs writes several), so the
// staging queue creeps up to its watermark; with replay.flow_counts_staged it does not.
TEST(FlowAdmitsTest, CountingStagedChunksAdmitsOnlyWhatTheLimiterWouldTakeWithThem) {
  RateLimiterOptions o;
  o.min_size_to_sample = 40;
  o.samples_per_insert = 32;
  o.error_buffer = 960;  // diff may be 320..2240
  auto limiter = RateLimiter::Create(o);
  ASSERT_TRUE(limiter.ok()) << limiter.status().ToString();
  RateLimiter& l = **limiter;
  l.RecordInsert(40);
  // Filled to the minimum, nothing sampled: diff = 1280, so 30 transitions fit, 3 chunks.
  ASSERT_TRUE(l.CanInsert(30));
  ASSERT_FALSE(l.CanInsert(31));
  EXPECT_TRUE(FlowAdmits(l, 0, 64, 10, false));
  EXPECT_TRUE(FlowAdmits(l, 0, 64, 10, true));   // nothing staged: the same rule
  EXPECT_TRUE(FlowAdmits(l, 2, 64, 10, true));   // 2 staged + 1 = 30
  EXPECT_FALSE(FlowAdmits(l, 3, 64, 10, true));  // 40 do not fit
  EXPECT_TRUE(FlowAdmits(l, 3, 64, 10, false));  // the default ignores what is staged
  EXPECT_TRUE(FlowAdmits(l, 40, 64, 10, false));
  // Sampling 10 transitions' worth makes room for one chunk more.
  ASSERT_TRUE(l.AwaitSample(320, std::chrono::milliseconds(0)).ok());
  EXPECT_TRUE(FlowAdmits(l, 3, 64, 10, true));
  EXPECT_FALSE(FlowAdmits(l, 4, 64, 10, true));
  // The watermark holds in both modes.
  EXPECT_FALSE(FlowAdmits(l, 64, 64, 10, false));
  EXPECT_FALSE(FlowAdmits(l, 64, 64, 10, true));
  // While filling up, staged chunks count too: 6 staged + 1 = 70 transitions is the most the
  // ratio allows before the first sample (2240 / 32).
  auto filling = RateLimiter::Create(o);
  ASSERT_TRUE(filling.ok());
  EXPECT_TRUE(FlowAdmits(**filling, 6, 64, 10, true));
  EXPECT_FALSE(FlowAdmits(**filling, 7, 64, 10, true));
  EXPECT_TRUE(FlowAdmits(**filling, 7, 64, 10, false));
}

// End to end with an actor of 4 envs: with flow_counts_staged, the staging queue stays far
// below the low watermark (64 chunks). On a quiet machine about one burst of 4 waits
// (max_staged 4-8). The flow state is advisory, and when the cores are starved the actor can
// write a few bursts on a stale "accepting": 23 was measured with the 2 cores running three
// training runs beside ctest -j2. So the bound is half the watermark, not one burst. This
// checks the end-to-end path; it does not tell the two rules apart: in this short run the
// default stays low too (5-11 measured), because how far its backlog grows depends on how
// often the flow thread wins the race above. The contrast is FlowAdmitsTest's.
TEST(ReplayServiceTest, FlowCountingStagedChunksKeepsNoBacklog) {
  const double fresh = MaxStagedWithAFastActorCountingStaged();
  EXPECT_LE(fresh, 32) << "with flow_counts_staged the staging queue should stay far below its watermark of 64";
}

}  // namespace
}  // namespace camrl::replay
