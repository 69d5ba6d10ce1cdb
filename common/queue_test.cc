#include "common/queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace camrl {
namespace {

using std::chrono::milliseconds;

TEST(Queue, PopsInPushOrder) {
  Queue<int> q(4);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(q.Push(i));
  for (int i = 0; i < 4; ++i) {
    int v = -1;
    ASSERT_EQ(q.Pop(&v), PopResult::kItem);
    EXPECT_EQ(v, i);
  }
  EXPECT_EQ(q.size(), 0u);
}

TEST(Queue, TryPushRefusesWhenFullAndLeavesTheItem) {
  Queue<std::unique_ptr<int>> q(1);
  auto a = std::make_unique<int>(1);
  auto b = std::make_unique<int>(2);
  ASSERT_TRUE(q.TryPush(&a));
  EXPECT_EQ(a, nullptr);
  EXPECT_FALSE(q.TryPush(&b));
  ASSERT_NE(b, nullptr);  // a refused item stays with the caller
  EXPECT_EQ(*b, 2);
}

TEST(Queue, PushBlocksWhileFullUntilAPopFreesASlot) {
  Queue<int> q(2);
  ASSERT_TRUE(q.Push(1));
  ASSERT_TRUE(q.Push(2));
  std::atomic<bool> pushed{false};
  std::thread pusher([&] {
    EXPECT_TRUE(q.Push(3));
    pushed = true;
  });
  // The pusher cannot get past a full queue, however long it is given.
  std::this_thread::sleep_for(milliseconds(20));
  EXPECT_FALSE(pushed.load());
  EXPECT_EQ(q.size(), 2u);
  int v = 0;
  ASSERT_EQ(q.Pop(&v), PopResult::kItem);
  EXPECT_EQ(v, 1);
  pusher.join();
  EXPECT_TRUE(pushed.load());
  ASSERT_EQ(q.Pop(&v), PopResult::kItem);
  EXPECT_EQ(v, 2);
  ASSERT_EQ(q.Pop(&v), PopResult::kItem);
  EXPECT_EQ(v, 3);
}

TEST(Queue, TimedPopTimesOutOnAnEmptyQueue) {
  Queue<int> q(1);
  int v = 7;
  EXPECT_EQ(q.PopFor(&v, milliseconds(5)), PopResult::kTimeout);
  EXPECT_EQ(v, 7);
  ASSERT_TRUE(q.Push(8));
  EXPECT_EQ(q.PopFor(&v, milliseconds(5)), PopResult::kItem);
  EXPECT_EQ(v, 8);
}

TEST(Queue, TimedPushTimesOutOnAFullQueueAndLeavesTheItem) {
  Queue<std::string> q(1);
  ASSERT_TRUE(q.Push("a"));
  std::string b = "b";
  EXPECT_FALSE(q.PushFor(&b, milliseconds(5)));
  EXPECT_EQ(b, "b");
  EXPECT_FALSE(q.closed());
  std::string v;
  ASSERT_EQ(q.Pop(&v), PopResult::kItem);
  EXPECT_TRUE(q.PushFor(&b, milliseconds(5)));
  EXPECT_EQ(q.size(), 1u);
}

TEST(Queue, CloseWakesABlockedPusherAndABlockedPopper) {
  Queue<int> full(1);
  ASSERT_TRUE(full.Push(0));
  Queue<int> empty(1);
  std::atomic<int> push_result{-1}, pop_result{-1};
  std::thread pusher([&] { push_result = full.Push(1) ? 1 : 0; });
  std::thread popper([&] {
    int v;
    pop_result = static_cast<int>(empty.Pop(&v));
  });
  full.Close();
  empty.Close();
  pusher.join();  // would hang if Close did not wake them
  popper.join();
  EXPECT_EQ(push_result.load(), 0);
  EXPECT_EQ(pop_result.load(), static_cast<int>(PopResult::kClosed));
}

TEST(Queue, APopAfterCloseDrainsWhatIsLeftThenReportsClosed) {
  Queue<std::string> q(3);
  ASSERT_TRUE(q.Push("a"));
  ASSERT_TRUE(q.Push("b"));
  q.Close();
  EXPECT_TRUE(q.closed());
  std::string late = "c";
  EXPECT_FALSE(q.Push(&late));
  EXPECT_EQ(late, "c");
  EXPECT_FALSE(q.TryPush(&late));
  std::string v;
  ASSERT_EQ(q.Pop(&v), PopResult::kItem);
  EXPECT_EQ(v, "a");
  ASSERT_EQ(q.PopFor(&v, milliseconds(1)), PopResult::kItem);
  EXPECT_EQ(v, "b");
  EXPECT_EQ(q.Pop(&v), PopResult::kClosed);
  EXPECT_EQ(q.PopFor(&v, milliseconds(1)), PopResult::kClosed);
}

TEST(Queue, ManyProducersAndConsumersLoseNothing) {
  Queue<int> q(3);
  constexpr int kPerProducer = 2000;
  std::vector<std::thread> producers;
  for (int p = 0; p < 3; ++p) {
    producers.emplace_back([&, p] {
      for (int i = 0; i < kPerProducer; ++i) ASSERT_TRUE(q.Push(p * kPerProducer + i));
    });
  }
  std::atomic<long long> sum{0};
  std::atomic<int> count{0};
  std::vector<std::thread> consumers;
  for (int c = 0; c < 2; ++c) {
    consumers.emplace_back([&] {
      int v;
      while (q.Pop(&v) == PopResult::kItem) {
        sum += v;
        ++count;
      }
    });
  }
  for (auto& t : producers) t.join();
  q.Close();
  for (auto& t : consumers) t.join();
  const long long n = 3 * kPerProducer;
  EXPECT_EQ(count.load(), n);
  EXPECT_EQ(sum.load(), n * (n - 1) / 2);
}

}  // namespace
}  // namespace camrl
