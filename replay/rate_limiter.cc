#include "replay/rate_limiter.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace camrl::replay {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

StatusOr<std::unique_ptr<RateLimiter>> RateLimiter::Create(const RateLimiterOptions& o) {
  if (o.min_size_to_sample < 1) return InvalidArgumentError("rate limiter: min_size_to_sample must be >= 1");
  if (o.max_insert < 1 || o.max_sample < 1) {
    return InvalidArgumentError("rate limiter: max_insert and max_sample must be >= 1");
  }
  if (!std::isfinite(o.samples_per_insert) || o.samples_per_insert < 0) {
    return InvalidArgumentError("rate limiter: samples_per_insert " + Num(o.samples_per_insert) + " must be >= 0");
  }
  if (o.samples_per_insert > 0) {
    const double need = std::max(o.samples_per_insert * o.max_insert, static_cast<double>(o.max_sample));
    if (!std::isfinite(o.error_buffer) || o.error_buffer < need) {
      return InvalidArgumentError(
          "rate limiter: error_buffer " + Num(o.error_buffer) + " can deadlock with samples_per_insert " +
          Num(o.samples_per_insert) + ", inserts of " + std::to_string(o.max_insert) + " and samples of " +
          std::to_string(o.max_sample) + ": it must be >= " + Num(need));
    }
  }
  return std::unique_ptr<RateLimiter>(new RateLimiter(o));
}

RateLimiter::RateLimiter(const RateLimiterOptions& o)
    : options_(o),
      min_diff_(o.samples_per_insert * static_cast<double>(o.min_size_to_sample) - o.error_buffer),
      max_diff_(o.samples_per_insert * static_cast<double>(o.min_size_to_sample) + o.error_buffer) {}

bool RateLimiter::CanInsertLocked(int n) const {
  if (options_.samples_per_insert <= 0) return true;
  // Still filling up, even after these n. (An insert that crosses min_size_to_sample is
  // left to the ratio check below, which admits it: error_buffer >= spi * max_insert.)
  if (counters_.inserted + static_cast<std::uint64_t>(std::max(0, n)) <= options_.min_size_to_sample) return true;
  const double diff = static_cast<double>(counters_.inserted) * options_.samples_per_insert -
                      static_cast<double>(counters_.sampled);
  return diff + n * options_.samples_per_insert <= max_diff_;
}

bool RateLimiter::CanSampleLocked(int n) const {
  if (counters_.inserted < options_.min_size_to_sample) return false;
  if (options_.samples_per_insert <= 0) return true;
  const double diff = static_cast<double>(counters_.inserted) * options_.samples_per_insert -
                      static_cast<double>(counters_.sampled);
  return diff - n >= min_diff_;
}

Status RateLimiter::Await(bool insert, int n, std::chrono::milliseconds timeout,
                          std::unique_lock<std::mutex>& lock) {
  auto can = [&] { return cancelled_ || (insert ? CanInsertLocked(n) : CanSampleLocked(n)); };
  if (cancelled_) return CancelledError("replay is stopping");
  if (can()) return Status::Ok();
  const auto start = std::chrono::steady_clock::now();
  (insert ? counters_.insert_waits : counters_.sample_waits)++;
  const bool ok = cv_.wait_for(lock, timeout, can);
  const auto waited = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start).count());
  (insert ? counters_.insert_blocked_ns : counters_.sample_blocked_ns) += waited;
  if (cancelled_) return CancelledError("replay is stopping");
  if (!ok) {
    return DeadlineExceededError(std::string(insert ? "insert" : "sample") + " of " + std::to_string(n) +
                                 " transitions not allowed within " + std::to_string(timeout.count()) + " ms");
  }
  return Status::Ok();
}

Status RateLimiter::AwaitCanInsert(int n, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  return Await(true, n, timeout, lock);
}

void RateLimiter::RecordInsert(int n) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    counters_.inserted += static_cast<std::uint64_t>(n);
  }
  cv_.notify_all();
}

Status RateLimiter::AwaitSample(int n, std::chrono::milliseconds timeout) {
  {
    std::unique_lock<std::mutex> lock(mu_);
    CAMRL_RETURN_IF_ERROR(Await(false, n, timeout, lock));
    counters_.sampled += static_cast<std::uint64_t>(n);
  }
  cv_.notify_all();
  return Status::Ok();
}

bool RateLimiter::CanInsert(int n) const {
  std::lock_guard<std::mutex> lock(mu_);
  return CanInsertLocked(n);
}

bool RateLimiter::CanSample(int n) const {
  std::lock_guard<std::mutex> lock(mu_);
  return CanSampleLocked(n);
}

void RateLimiter::RestoreCounts(std::uint64_t inserted, std::uint64_t sampled) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    counters_.inserted = inserted;
    counters_.sampled = sampled;
  }
  cv_.notify_all();
}

void RateLimiter::Cancel() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled_ = true;
  }
  cv_.notify_all();
}

RateLimiter::Counters RateLimiter::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counters_;
}

}  // namespace camrl::replay
