// In-process transport tests: several participants in one process over loopback, on a
// domain id derived from the pid so parallel test processes never collide, and with an
// experiment name per test so tests in one process do not see each other either.
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <thread>

#include "common/transport/chunk_channel.h"
#include "common/transport/control_channel.h"
#include "common/transport/participant.h"
#include "common/transport/participant_impl.h"
#include "common/transport/wire_convert.h"  // the idlc wire types (camrl.h)
#include "common/transport/sample_channel.h"
#include "common/transport/stats_channel.h"
#include "common/transport/weights_channel.h"

namespace camrl::transport {
namespace {

using std::chrono::milliseconds;

std::uint32_t TestDomain() { return 100 + static_cast<std::uint32_t>(getpid()) % 120; }

std::string Experiment(const std::string& tag) {
  return std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" + tag + "-" +
         std::to_string(getpid());
}

Participant Join(const std::string& experiment) {
  auto p = Participant::Create(TestDomain(), experiment);
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return std::move(p).value();
}

template <typename T>
std::unique_ptr<T> Must(StatusOr<std::unique_ptr<T>> r) {
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? std::move(r).value() : nullptr;
}

bool WaitFor(const std::function<bool()>& done, milliseconds timeout = milliseconds(5000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

Weights MakeWeights(std::uint64_t version, std::uint64_t arch, std::size_t bytes = 1000) {
  Weights w;
  w.version = version;
  w.learner_step = version * 10;
  w.architecture_hash = arch;
  w.payload.assign(bytes, static_cast<std::uint8_t>(version));
  return w;
}

TrajectoryChunk MakeChunk(int n, std::uint8_t fill) {
  TrajectoryChunk c;
  c.frames.assign((n + 1) * kFrameBytes, fill);
  c.actions.assign(n, 1);
  c.rewards.assign(n, 0.25f);
  c.errors.assign(n, 0.5f);
  c.terminals.assign(n, 0);
  return c;
}

TEST(TransportTest, RejectsBadExperimentName) {
  EXPECT_FALSE(Participant::Create(TestDomain(), "").ok());
  EXPECT_FALSE(Participant::Create(TestDomain(), "a b").ok());
  EXPECT_FALSE(Participant::Create(231, "x").ok());
}

TEST(TransportTest, LateJoinerGetsNewestWeightsOnly) {
  Participant learner = Join(Experiment("a"));
  auto pub = Must(WeightsPublisher::Create(learner));
  for (std::uint64_t v = 1; v <= 3; ++v) {
    Weights w = MakeWeights(v, 99, 1200 * 1000);
    ASSERT_TRUE(pub->Publish(&w).ok());
  }
  std::this_thread::sleep_for(milliseconds(200));
  Participant actor = Join(Experiment("a"));
  WeightsSubscriberOptions opts;
  opts.expected_architecture_hash = 99;
  auto sub = Must(WeightsSubscriber::Create(actor, opts));
  auto w = sub->WaitForNewer(0, milliseconds(5000));
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->version, 3u);
  EXPECT_EQ(w->learner_step, 30u);
  EXPECT_EQ(w->payload.size(), 1200u * 1000u);
  EXPECT_EQ(w->payload[0], 3);
  EXPECT_EQ(sub->PollNewer(3), nullptr);
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_EQ(sub->counters().received, 1u);  // v1 and v2 never delivered
}

TEST(TransportTest, PartitionsIsolateExperiments) {
  Participant a = Join(Experiment("one")), same = Join(Experiment("one")), other = Join(Experiment("two"));
  auto sub_same = Must(WeightsSubscriber::Create(same, {}));
  auto sub_other = Must(WeightsSubscriber::Create(other, {}));
  auto stats_other = Must(StatsSubscriber::Create(other));
  auto stats_same = Must(StatsSubscriber::Create(same));
  auto pub = Must(WeightsPublisher::Create(a));
  auto stats = Must(StatsPublisher::Create(a, "actor", 7));
  Weights w = MakeWeights(5, 1);
  ASSERT_TRUE(pub->Publish(&w).ok());
  ASSERT_NE(sub_same->WaitForNewer(0, milliseconds(5000)), nullptr);
  for (int i = 0; i < 20 && !stats_same->Latest("actor", 7); ++i) {
    ASSERT_TRUE(stats->Publish({{"steps", 12.0}}).ok());
    std::this_thread::sleep_for(milliseconds(50));
  }
  auto s = stats_same->Latest("actor", 7);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->Get("steps"), 12.0);
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(sub_other->PollNewer(0), nullptr);
  EXPECT_TRUE(stats_other->Latest().empty());
  EXPECT_EQ(pub->matched_subscribers(), 1);
}

TEST(TransportTest, EveryStatsMessageCarriesThePublishersCpuUse) {
  Participant a = Join(Experiment("cpu")), b = Join(Experiment("cpu"));
  auto sub = Must(StatsSubscriber::Create(b));
  auto pub = Must(StatsPublisher::Create(a, "replay", 0));
  for (int i = 0; i < 20 && !sub->Latest("replay", 0); ++i) {
    ASSERT_TRUE(pub->Publish({{"size", 3.0}}).ok());
    std::this_thread::sleep_for(milliseconds(50));
  }
  auto s = sub->Latest("replay", 0);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->Get("size"), 3.0);
  const double cpu = s->Get("cpu_percent", -2);
  EXPECT_GE(cpu, 0);   // measured, not missing (-2) or unknown (-1)
  EXPECT_LT(cpu, 400);  // this test process is far from four busy cores
}

TEST(TransportTest, SubscriberRejectsWrongArchitecture) {
  Participant a = Join(Experiment("a")), b = Join(Experiment("a"));
  WeightsSubscriberOptions opts;
  opts.expected_architecture_hash = 1234;
  auto sub = Must(WeightsSubscriber::Create(b, opts));
  auto pub = Must(WeightsPublisher::Create(a));
  ASSERT_TRUE(WaitFor([&] { return pub->matched_subscribers() > 0; }));
  Weights bad = MakeWeights(1, 999);
  ASSERT_TRUE(pub->Publish(&bad).ok());
  for (int i = 0; i < 100 && sub->counters().rejected == 0; ++i) std::this_thread::sleep_for(milliseconds(20));
  EXPECT_EQ(sub->counters().rejected, 1u);
  EXPECT_NE(sub->last_rejection().find("architecture"), std::string::npos) << sub->last_rejection();
  Weights good = MakeWeights(2, 1234);
  ASSERT_TRUE(pub->Publish(&good).ok());
  auto got = sub->WaitForNewer(0, milliseconds(5000));
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->version, 2u);
}

TEST(TransportTest, SampleRequestReplyRoundTrip) {
  Participant replay = Join(Experiment("a")), learner = Join(Experiment("a"));
  std::atomic<int> served{0};
  auto server = Must(SampleServer::Create(replay, {}, [&](const SampleRequest& r, SampleBatch* out) {
    out->Resize(r.batch_size, 0);
    for (std::uint32_t i = 0; i < r.batch_size; ++i) {
      out->actions[i] = static_cast<std::int32_t>(r.request_id % 5);
      out->rewards[i] = static_cast<float>(r.request_id);
    }
    out->replay_size = 500;
    ++served;
    return Status::Ok();
  }));
  SampleClientOptions o;
  o.learner_id = 3;
  o.batch_size = 8;
  o.in_flight = 3;
  auto client = Must(SampleClient::Create(learner, o));
  ASSERT_TRUE(client->WaitForServer(milliseconds(5000)).ok());
  SampleBatch b;
  std::uint64_t last = 0;
  for (int i = 0; i < 20; ++i) {
    Status s = client->Next(&b, milliseconds(5000));
    ASSERT_TRUE(s.ok()) << s.ToString();
    EXPECT_EQ(b.learner_id, 3u);
    EXPECT_EQ(b.batch_size, 8u);
    EXPECT_EQ(b.obs.size(), 8 * kFrameBytes);
    EXPECT_EQ(b.rewards[0], static_cast<float>(b.request_id));
    EXPECT_GT(b.request_id, last);  // one replay thread answers in order
    last = b.request_id;
  }
  const auto c = client->counters();
  EXPECT_GE(c.replies_received, 20u);  // plus the ones already buffered
  EXPECT_GE(c.requests_sent, 20u + 3u - 1u);  // the pipeline stays full
  EXPECT_EQ(c.replies_rejected, 0u);
}

// A sample server's handler: an all-zero batch of the requested size.
Status ServeEmptyBatch(const SampleRequest& r, SampleBatch* out) {
  out->Resize(r.batch_size, 0);
  out->replay_size = 500;
  return Status::Ok();
}

// A replay whose replies carry a non-finite continuous action (a wrong or hostile peer): the
// learner's client takes none of them, counts each, and names the field.
TEST(TransportTest, ReplyWithANonFiniteActionIsRejectedCountedAndNamed) {
  Participant replay = Join(Experiment("a")), learner = Join(Experiment("a"));
  auto server = Must(SampleServer::Create(replay, {}, [&](const SampleRequest& r, SampleBatch* out) {
    out->Resize(r.batch_size, 3);
    out->continuous_actions[4] = std::nanf("");
    out->replay_size = 500;
    return Status::Ok();
  }));
  SampleClientOptions o;
  o.batch_size = 4;
  o.in_flight = 1;
  o.expected_action_dim = 3;
  auto client = Must(SampleClient::Create(learner, o));
  ASSERT_TRUE(client->WaitForServer(milliseconds(5000)).ok());
  SampleBatch b;
  EXPECT_EQ(client->Next(&b, milliseconds(800)).code(), StatusCode::kDeadlineExceeded);
  ASSERT_TRUE(WaitFor([&] { return client->counters().replies_rejected >= 1; }));
  const auto c = client->counters();
  EXPECT_EQ(c.replies_received, 0u);
  EXPECT_NE(c.last_rejection.find("continuous_actions[4] is not finite"), std::string::npos)
      << c.last_rejection;
}

// A replay held up past the learner's resend_after (here by its rate limiter) gets the same
// request twice; it must sample it once, or a second batch of its budget goes to a reply the
// learner throws away.
TEST(TransportTest, ResentRequestIsAnsweredOnce) {
  Participant replay = Join(Experiment("a")), learner = Join(Experiment("a"));
  std::atomic<int> handled{0};
  auto server = Must(SampleServer::Create(replay, {}, [&](const SampleRequest& r, SampleBatch* out) {
    if (handled++ == 0) std::this_thread::sleep_for(milliseconds(600));  // several resend periods
    return ServeEmptyBatch(r, out);
  }));
  SampleClientOptions o;
  o.batch_size = 4;
  o.in_flight = 1;
  o.resend_after = milliseconds(100);
  auto client = Must(SampleClient::Create(learner, o));
  ASSERT_TRUE(client->WaitForServer(milliseconds(5000)).ok());
  SampleBatch b;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(client->Next(&b, milliseconds(5000)).ok());
  ASSERT_GE(client->counters().requests_resent, 1u);
  // Each resend reaches the server after the first copy's reply, while the pipeline's next
  // request (sent with that reply's arrival) may still be on the wire.
  ASSERT_TRUE(WaitFor([&] { return server->counters().duplicates == client->counters().requests_resent; }));
  std::this_thread::sleep_for(milliseconds(200));
  const auto sc = server->counters();
  const auto cc = client->counters();
  EXPECT_EQ(sc.duplicates, cc.requests_resent);
  EXPECT_EQ(static_cast<std::uint64_t>(handled.load()), cc.requests_sent);  // once per distinct request
  EXPECT_EQ(sc.replies, cc.requests_sent);
  EXPECT_EQ(cc.replies_rejected, 0u);
}

// A learner restarted with the same id must not reuse request ids the replay has answered
// for its previous life, or the replay would skip them as resends and the learner would wait.
TEST(TransportTest, RestartedClientIsServedDespiteTheAnsweredIds) {
  Participant replay = Join(Experiment("a"));
  auto server = Must(SampleServer::Create(replay, {}, ServeEmptyBatch));
  SampleClientOptions o;
  o.batch_size = 4;
  o.in_flight = 2;
  std::uint64_t first_life_id = 0;
  for (int life = 0; life < 2; ++life) {
    Participant learner = Join(Experiment("a"));
    auto client = Must(SampleClient::Create(learner, o));
    ASSERT_TRUE(client->WaitForServer(milliseconds(5000)).ok());
    SampleBatch b;
    for (int i = 0; i < 5; ++i) {
      Status s = client->Next(&b, milliseconds(5000));
      ASSERT_TRUE(s.ok()) << "life " << life << ": " << s.ToString();
    }
    if (life == 0) first_life_id = b.request_id;
    if (life == 1) {
      EXPECT_NE(b.request_id, first_life_id);
    }
  }
  EXPECT_EQ(server->counters().duplicates, 0u);
}

TEST(TransportTest, SampleClientTimesOutWithoutServer) {
  Participant learner = Join(Experiment("a"));
  auto client = Must(SampleClient::Create(learner, {}));
  Status s = client->WaitForServer(milliseconds(100));
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(s.message().find("camrl replay"), std::string::npos);
}

TEST(TransportTest, ChunksAreNeverLostUnderBackPressure) {
  Participant replay = Join(Experiment("a")), actor = Join(Experiment("a"));
  std::atomic<int> received{0};
  std::atomic<std::uint64_t> next_expected{0};
  std::atomic<bool> in_order{true};
  ChunkReaderOptions ro;
  ro.max_queued_chunks = 2;
  auto reader = Must(ChunkReader::Create(replay, ro, [&](TrajectoryChunk&& c) {
    if (c.sequence != next_expected.load()) in_order = false;
    next_expected = c.sequence + 1;
    if (c.frames.size() != 11 * kFrameBytes || c.frames[0] != static_cast<std::uint8_t>(c.sequence)) in_order = false;
    std::this_thread::sleep_for(milliseconds(40));  // a replay slower than max_blocking_time
    ++received;
  }));
  ChunkWriterOptions wo;
  wo.actor_id = 4;
  wo.max_blocking_time = milliseconds(20);
  wo.max_queued_chunks = 2;
  auto writer = Must(ChunkWriter::Create(actor, wo));
  ASSERT_TRUE(writer->WaitForReader(milliseconds(5000)));
  const int kChunks = 30;
  for (int i = 0; i < kChunks; ++i) {
    TrajectoryChunk c = MakeChunk(10, static_cast<std::uint8_t>(i));
    ASSERT_TRUE(writer->Write(&c).ok());
    EXPECT_EQ(c.sequence, static_cast<std::uint64_t>(i));
    EXPECT_EQ(c.actor_id, 4u);
  }
  for (int i = 0; i < 500 && received.load() < kChunks; ++i) std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(received.load(), kChunks);
  EXPECT_TRUE(in_order.load());
  EXPECT_GT(writer->counters().write_timeouts, 0u);  // the writer felt the back-pressure
  EXPECT_EQ(writer->counters().chunks_written, static_cast<std::uint64_t>(kChunks));
}

TEST(TransportTest, ChunkWriteCanBeCancelled) {
  Participant replay = Join(Experiment("a")), actor = Join(Experiment("a"));
  std::atomic<bool> release{false};
  ChunkReaderOptions ro;
  ro.max_queued_chunks = 1;
  auto reader = Must(ChunkReader::Create(replay, ro, [&](TrajectoryChunk&&) {
    while (!release.load()) std::this_thread::sleep_for(milliseconds(5));
  }));
  ChunkWriterOptions wo;
  wo.max_blocking_time = milliseconds(20);
  wo.max_queued_chunks = 1;
  auto writer = Must(ChunkWriter::Create(actor, wo));
  ASSERT_TRUE(writer->WaitForReader(milliseconds(5000)));
  std::atomic<bool> cancel{false};
  Status last;
  std::thread t([&] {
    for (int i = 0; i < 100 && last.ok(); ++i) {
      TrajectoryChunk c = MakeChunk(2, 0);
      last = writer->Write(&c, &cancel);
    }
  });
  std::this_thread::sleep_for(milliseconds(300));
  cancel = true;
  t.join();
  EXPECT_EQ(last.code(), StatusCode::kCancelled);
  release = true;
}

TEST(TransportTest, StopReachesEveryoneIncludingLateJoiners) {
  Participant orchestrator = Join(Experiment("a")), actor = Join(Experiment("a"));
  auto ctl_actor = Must(ControlChannel::Create(actor));
  auto ctl = Must(ControlChannel::Create(orchestrator));
  EXPECT_FALSE(ctl_actor->stop_requested());
  std::this_thread::sleep_for(milliseconds(200));
  ASSERT_TRUE(ctl->RequestStop("test over").ok());
  EXPECT_TRUE(ctl_actor->WaitForStop(milliseconds(5000)));
  EXPECT_EQ(ctl_actor->stop_reason(), "test over");
  Participant late = Join(Experiment("a"));
  auto ctl_late = Must(ControlChannel::Create(late));
  EXPECT_TRUE(ctl_late->WaitForStop(milliseconds(5000)));
}

TEST(TransportTest, AnUnknownControlCommandFromAPeerIsIgnoredAndCounted) {
  Participant rogue = Join(Experiment("a")), actor = Join(Experiment("a"));
  auto ctl_actor = Must(ControlChannel::Create(actor));
  Qos qos = ReliableKeepLastQos(1, /*transient_local=*/true);
  auto writer = rogue.impl()->CreateWriter(&camrl_wire_Control_desc, "camrl_control", qos.get());
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  std::this_thread::sleep_for(milliseconds(200));
  camrl_wire_Control w{};
  w.command = 7;
  w.reason = const_cast<char*>("not a command");
  ASSERT_GE(dds_write(writer->get(), &w), 0);
  const auto deadline = std::chrono::steady_clock::now() + milliseconds(5000);
  while (ctl_actor->rejected() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  EXPECT_EQ(ctl_actor->rejected(), 1u);
  EXPECT_FALSE(ctl_actor->stop_requested());
  // A real stop still works after it.
  w.command = 1;
  w.reason = const_cast<char*>("done");
  ASSERT_GE(dds_write(writer->get(), &w), 0);
  EXPECT_TRUE(ctl_actor->WaitForStop(milliseconds(5000)));
  EXPECT_EQ(ctl_actor->stop_reason(), "done");
}

}  // namespace
}  // namespace camrl::transport
