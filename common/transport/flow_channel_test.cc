// Flow-control topic in one process over loopback (domain from the pid, experiment per
// test): a missing replay never blocks, a non-accepting state blocks until an accepting
// one arrives, late joiners get the newest state, stale or orphaned states are ignored.
#include "common/transport/flow_channel.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <functional>
#include <thread>

namespace camrl::transport {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

std::uint32_t TestDomain() { return 100 + static_cast<std::uint32_t>(getpid()) % 120; }

Participant Join() {
  const std::string experiment =
      std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" + std::to_string(getpid());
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
  const auto deadline = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

FlowState State(bool accepting, std::uint32_t staged = 0) {
  FlowState s;
  s.accepting = accepting;
  s.staged_chunks = staged;
  s.staging_capacity = 512;
  s.inserted_total = 1000 + staged;
  return s;
}

TEST(FlowChannelTest, NoStateEverReceivedMeansAccepting) {
  Participant p = Join();
  auto sub = Must(FlowSubscriber::Create(p));
  const auto t0 = Clock::now();
  EXPECT_TRUE(sub->WaitUntilAccepting(milliseconds(2000)));
  EXPECT_LT(Clock::now() - t0, milliseconds(100));
  EXPECT_FALSE(sub->Latest().has_value());
  EXPECT_EQ(sub->counters().waits, 0u);
}

TEST(FlowChannelTest, NotAcceptingBlocksUntilAcceptingArrives) {
  Participant p = Join();
  auto pub = Must(FlowPublisher::Create(p));
  auto sub = Must(FlowSubscriber::Create(p));
  ASSERT_TRUE(WaitFor([&] { return pub->matched_subscribers() >= 1; }));
  ASSERT_TRUE(pub->Publish(State(false, 300)).ok());
  ASSERT_TRUE(WaitFor([&] { return sub->Latest().has_value(); }));
  EXPECT_FALSE(sub->Latest()->accepting);
  EXPECT_EQ(sub->Latest()->staged_chunks, 300u);
  EXPECT_EQ(sub->Latest()->sequence, 0u);
  EXPECT_GT(sub->Latest()->issued_ns, 0u);

  EXPECT_FALSE(sub->WaitUntilAccepting(milliseconds(60)));
  EXPECT_EQ(sub->counters().waits, 1u);
  EXPECT_EQ(sub->counters().timeouts, 1u);

  std::thread later([&] {
    std::this_thread::sleep_for(milliseconds(150));
    EXPECT_TRUE(pub->Publish(State(true, 10)).ok());
  });
  const auto t0 = Clock::now();
  EXPECT_TRUE(sub->WaitUntilAccepting(milliseconds(5000)));
  const auto waited = Clock::now() - t0;
  later.join();
  EXPECT_GE(waited, milliseconds(100));
  EXPECT_LT(waited, milliseconds(3000));
  EXPECT_EQ(sub->Latest()->sequence, 1u);
  EXPECT_EQ(pub->published(), 2u);
  const auto c = sub->counters();
  EXPECT_EQ(c.states_received, 2u);
  EXPECT_EQ(c.waits, 2u);
  EXPECT_EQ(c.timeouts, 1u);
  EXPECT_GE(c.blocked_ns, 150'000'000u);  // 60 ms timed out + >= 100 ms until accepting
}

TEST(FlowChannelTest, AnInconsistentStateFromAPeerIsIgnoredAndCounted) {
  Participant p = Join();
  auto pub = Must(FlowPublisher::Create(p));
  auto sub = Must(FlowSubscriber::Create(p));
  ASSERT_TRUE(WaitFor([&] { return pub->matched_subscribers() >= 1; }));
  ASSERT_TRUE(pub->Publish(State(false, 300)).ok());
  ASSERT_TRUE(WaitFor([&] { return sub->counters().states_received == 1; }));
  // Published one at a time: the reader keeps only the newest sample (KEEP_LAST 1).
  FlowState hostile = State(true, 600);  // "accepting" with more staged than the capacity
  ASSERT_TRUE(pub->Publish(hostile).ok());
  ASSERT_TRUE(WaitFor([&] { return sub->counters().states_rejected == 1; }));
  hostile = State(true);
  hostile.staging_capacity = 0;
  ASSERT_TRUE(pub->Publish(hostile).ok());
  ASSERT_TRUE(WaitFor([&] { return sub->counters().states_rejected == 2; }));
  EXPECT_EQ(sub->counters().states_received, 3u);
  EXPECT_FALSE(sub->Latest()->accepting);  // the last valid state stands
  EXPECT_EQ(sub->Latest()->staged_chunks, 300u);
  EXPECT_FALSE(sub->WaitUntilAccepting(milliseconds(30)));
}

TEST(FlowStateValidation, CapacityAndAdmissionMustAgree) {
  EXPECT_TRUE(ValidateFlowState(State(true, 511)).ok());
  EXPECT_TRUE(ValidateFlowState(State(false, 513)).ok());  // a stopping replay may overfill
  Status s = ValidateFlowState(State(true, 512));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("512 of 512"), std::string::npos) << s.message();
  FlowState f = State(false);
  f.staging_capacity = 0;
  EXPECT_NE(ValidateFlowState(f).message().find("staging_capacity"), std::string::npos);
}

TEST(FlowChannelTest, LateJoinerGetsNewestState) {
  Participant p = Join();
  auto pub = Must(FlowPublisher::Create(p));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(pub->Publish(State(i != 2, static_cast<std::uint32_t>(i))).ok());
  auto sub = Must(FlowSubscriber::Create(p));
  ASSERT_TRUE(WaitFor([&] { return sub->Latest().has_value(); }));
  std::this_thread::sleep_for(milliseconds(100));  // anything older would have arrived by now
  EXPECT_EQ(sub->Latest()->sequence, 2u);
  EXPECT_FALSE(sub->Latest()->accepting);
  EXPECT_EQ(sub->counters().states_received, 1u);
  EXPECT_FALSE(sub->WaitUntilAccepting(milliseconds(30)));
}

TEST(FlowChannelTest, StaleStateIsIgnored) {
  Participant p = Join();
  auto pub = Must(FlowPublisher::Create(p));
  FlowSubscriberOptions o;
  o.stale_after = milliseconds(200);
  auto sub = Must(FlowSubscriber::Create(p, o));
  ASSERT_TRUE(WaitFor([&] { return pub->matched_subscribers() >= 1; }));
  ASSERT_TRUE(pub->Publish(State(false)).ok());
  ASSERT_TRUE(WaitFor([&] { return sub->Latest().has_value(); }));
  const auto t0 = Clock::now();
  EXPECT_TRUE(sub->WaitUntilAccepting(milliseconds(5000)));  // no heartbeat: stale after 200 ms
  EXPECT_GE(Clock::now() - t0, milliseconds(100));
  EXPECT_LT(Clock::now() - t0, milliseconds(2000));
  EXPECT_EQ(sub->counters().bypassed, 1u);  // a write past "not accepting", counted
}

TEST(FlowChannelTest, VanishedReplayDoesNotBlockActors) {
  Participant p = Join();
  auto pub = Must(FlowPublisher::Create(p));
  FlowSubscriberOptions o;
  o.stale_after = milliseconds(0);  // never stale: only the lost match can release
  auto sub = Must(FlowSubscriber::Create(p, o));
  ASSERT_TRUE(WaitFor([&] { return pub->matched_subscribers() >= 1; }));
  ASSERT_TRUE(pub->Publish(State(false)).ok());
  ASSERT_TRUE(WaitFor([&] { return sub->Latest().has_value(); }));
  EXPECT_FALSE(sub->WaitUntilAccepting(milliseconds(30)));
  EXPECT_EQ(sub->counters().bypassed, 0u);
  pub.reset();
  EXPECT_TRUE(sub->WaitUntilAccepting(milliseconds(5000)));
  EXPECT_GE(sub->counters().bypassed, 1u);
}

TEST(FlowChannelTest, RejectsNegativeStaleness) {
  Participant p = Join();
  FlowSubscriberOptions o;
  o.stale_after = milliseconds(-1);
  EXPECT_FALSE(FlowSubscriber::Create(p, o).ok());
}

}  // namespace
}  // namespace camrl::transport
