#include "replay/rate_limiter.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace camrl::replay {
namespace {

using std::chrono::milliseconds;

std::unique_ptr<RateLimiter> Make(std::uint64_t min_size, double spi, double error_buffer, int max_insert = 10,
                                  int max_sample = 32) {
  RateLimiterOptions o;
  o.min_size_to_sample = min_size;
  o.samples_per_insert = spi;
  o.error_buffer = error_buffer;
  o.max_insert = max_insert;
  o.max_sample = max_sample;
  auto r = RateLimiter::Create(o);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? std::move(r).value() : nullptr;
}

TEST(RateLimiterTest, BlocksSamplesUntilMinSizeReached) {
  auto r = Make(100, 32, 2048);
  EXPECT_FALSE(r->CanSample(32));
  EXPECT_EQ(r->AwaitSample(32, milliseconds(10)).code(), StatusCode::kDeadlineExceeded);
  for (int i = 0; i < 9; ++i) r->RecordInsert(10);
  EXPECT_FALSE(r->CanSample(32));
  r->RecordInsert(10);
  EXPECT_TRUE(r->CanSample(32));
  EXPECT_TRUE(r->AwaitSample(32, milliseconds(10)).ok());
}

TEST(RateLimiterTest, SamplesPerInsertIsEnforced) {
  // spi 4, error buffer 40: after the minimum, sampled ~= 4 x inserted within +-40.
  auto r = Make(10, 4, 40, 10, 8);
  r->RecordInsert(10);  // min size reached: diff = 40 - 0 = 40 = (min_diff 0 .. max_diff 80) centre
  EXPECT_TRUE(r->CanInsert(10));   // diff would be 80 <= 80
  EXPECT_FALSE(r->CanInsert(11));  // 84 > 80
  int samples = 0;
  while (r->CanSample(8)) {
    ASSERT_TRUE(r->AwaitSample(8, milliseconds(1)).ok());
    ++samples;
  }
  EXPECT_EQ(samples, 5);  // 40 / 8: diff drops to 0 = min_diff
  EXPECT_EQ(r->counters().sampled, 40u);
  // More inserts unlock more samples, in the configured ratio.
  r->RecordInsert(10);  // diff 40
  samples = 0;
  while (r->CanSample(8)) {
    ASSERT_TRUE(r->AwaitSample(8, milliseconds(1)).ok());
    ++samples;
  }
  EXPECT_EQ(samples, 5);
  const auto c = r->counters();
  EXPECT_NEAR(static_cast<double>(c.sampled) / c.inserted, 4.0, 1e-9);
}

TEST(RateLimiterTest, InsertsBlockWhenSamplesLagAndResumeAfterSampling) {
  auto r = Make(10, 4, 40, 10, 8);
  r->RecordInsert(10);
  r->RecordInsert(10);  // diff 80 = max
  EXPECT_FALSE(r->CanInsert(1));
  std::atomic<bool> inserted{false};
  std::thread inserter([&] {
    EXPECT_TRUE(r->AwaitCanInsert(10, milliseconds(5000)).ok());
    inserted = true;
  });
  std::this_thread::sleep_for(milliseconds(30));
  EXPECT_FALSE(inserted.load());
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(r->AwaitSample(8, milliseconds(100)).ok());  // diff 40
  inserter.join();
  EXPECT_TRUE(inserted.load());
  EXPECT_GE(r->counters().insert_waits, 1u);
  EXPECT_GT(r->counters().insert_blocked_ns, 0u);
}

TEST(RateLimiterTest, RefusesDeadlockingSettings) {
  RateLimiterOptions o;
  o.min_size_to_sample = 500;
  o.samples_per_insert = 32;
  o.max_insert = 10;
  o.max_sample = 32;
  o.error_buffer = 100;  // < 32 x 10 = 320
  auto r = RateLimiter::Create(o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("error_buffer"), std::string::npos) << r.status().message();
  o.error_buffer = 320;
  EXPECT_TRUE(RateLimiter::Create(o).ok());
  o.samples_per_insert = 0.5;
  o.error_buffer = 20;  // < batch 32
  EXPECT_FALSE(RateLimiter::Create(o).ok());
  o.min_size_to_sample = 0;
  o.error_buffer = 1000;
  EXPECT_FALSE(RateLimiter::Create(o).ok());
}

TEST(RateLimiterTest, AcceptedSettingsNeverDeadlockUnderAlternation) {
  // The smallest accepted error buffer: alternate "insert if allowed, else sample" and
  // check that one of the two is always possible.
  auto r = Make(50, 8, 80, 10, 32);
  for (int step = 0; step < 10000; ++step) {
    const bool can_insert = r->CanInsert(10), can_sample = r->CanSample(32);
    ASSERT_TRUE(can_insert || can_sample) << "deadlock at step " << step;
    if (can_sample && (step % 3 != 0 || !can_insert)) {
      ASSERT_TRUE(r->AwaitSample(32, milliseconds(1)).ok());
    } else {
      r->RecordInsert(10);
    }
  }
}

TEST(RateLimiterTest, ZeroSamplesPerInsertOnlyAppliesMinSize) {
  auto r = Make(20, 0, 0);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(r->CanInsert(10));
  EXPECT_FALSE(r->CanSample(1));
  r->RecordInsert(20);
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(r->AwaitSample(32, milliseconds(1)).ok());
}

TEST(RateLimiterTest, CancelWakesWaiters) {
  auto r = Make(100, 32, 2048);
  Status sample_status, insert_status;
  std::thread sampler([&] { sample_status = r->AwaitSample(32, milliseconds(10000)); });
  std::this_thread::sleep_for(milliseconds(20));
  r->Cancel();
  sampler.join();
  EXPECT_EQ(sample_status.code(), StatusCode::kCancelled);
  EXPECT_EQ(r->AwaitCanInsert(1, milliseconds(10)).code(), StatusCode::kCancelled);
}

}  // namespace
}  // namespace camrl::replay
