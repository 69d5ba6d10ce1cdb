// RateLimiter: decides when the replay may insert and when it may be sampled, in the
// spirit of Reverb's. Sampling waits until min_size_to_sample transitions were inserted;
// after that the ratio of sampled to inserted transitions is held near samples_per_insert:
//   diff = inserted * samples_per_insert - sampled
// must stay within [min_diff, max_diff] = spi * min_size -/+ error_buffer. An insert that
// would push diff above max_diff waits (the actors are too fast: back-pressure); a sample
// that would pull it below min_diff waits (the learner is too fast). With
// samples_per_insert = 0 only the minimum size applies. DDS-free.
//
// Settings that can deadlock are refused by Create: with inserts of up to max_insert
// transitions at once and samples of up to max_sample transitions, both can be blocked at
// the same time unless error_buffer >= max(spi * max_insert, max_sample).
//
// Thread safety: all methods are thread-safe. Intended use: one inserting thread calls
// AwaitCanInsert, inserts into the table, then RecordInsert; any sampling thread calls
// AwaitSample (which records the sample), then samples the table.
#ifndef CAMRL_REPLAY_RATE_LIMITER_H_
#define CAMRL_REPLAY_RATE_LIMITER_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>

#include "common/status.h"

namespace camrl::replay {

struct RateLimiterOptions {
  std::uint64_t min_size_to_sample = 500;  // transitions inserted before the first sample
  double samples_per_insert = 32;          // target sampled/inserted ratio; 0 = no ratio limit
  double error_buffer = 2048;              // allowed drift of diff, in sampled transitions
  int max_insert = 10;                     // largest insert (chunk length K)
  int max_sample = 32;                     // largest sample (batch size)
};

class RateLimiter {
 public:
  struct Counters {
    std::uint64_t inserted = 0;          // transitions recorded as inserted
    std::uint64_t sampled = 0;           // transitions recorded as sampled
    std::uint64_t insert_waits = 0;      // AwaitCanInsert calls that had to wait
    std::uint64_t sample_waits = 0;      // AwaitSample calls that had to wait
    std::uint64_t insert_blocked_ns = 0; // total time inserts waited
    std::uint64_t sample_blocked_ns = 0; // total time samples waited
  };

  // InvalidArgument naming the setting when it can deadlock or is out of range.
  static StatusOr<std::unique_ptr<RateLimiter>> Create(const RateLimiterOptions& options);

  // Blocks until inserting n transitions is allowed. OK, DeadlineExceeded after timeout,
  // Cancelled after Cancel(). Does not record anything: call RecordInsert after inserting.
  Status AwaitCanInsert(int n, std::chrono::milliseconds timeout);
  void RecordInsert(int n);

  // Blocks until sampling n transitions is allowed, then records them as sampled.
  Status AwaitSample(int n, std::chrono::milliseconds timeout);

  // Non-blocking checks (for tests and stats).
  bool CanInsert(int n) const;
  bool CanSample(int n) const;

  // Sets the inserted/sampled totals (restoring a replay snapshot), then wakes waiters.
  void RestoreCounts(std::uint64_t inserted, std::uint64_t sampled);

  // Wakes every waiter with Cancelled, now and in the future. Irreversible.
  void Cancel();

  Counters counters() const;
  const RateLimiterOptions& options() const { return options_; }

 private:
  explicit RateLimiter(const RateLimiterOptions& options);
  bool CanInsertLocked(int n) const;
  bool CanSampleLocked(int n) const;
  Status Await(bool insert, int n, std::chrono::milliseconds timeout, std::unique_lock<std::mutex>& lock);

  const RateLimiterOptions options_;
  const double min_diff_, max_diff_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool cancelled_ = false;  // guarded by mu_
  Counters counters_;       // guarded by mu_
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_RATE_LIMITER_H_
