#include "common/nn/thread_pool.h"

#include <sched.h>

#include <algorithm>
#include <map>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "common/status.h"

namespace camrl::nn {

namespace {
void Range(int n, int parts, int w, int* begin, int* end) {
  *begin = static_cast<int>(static_cast<long>(n) * w / parts);
  *end = static_cast<int>(static_cast<long>(n) * (w + 1) / parts);
}

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

// Spins until done() or kSpin has passed; returns done().
template <typename Done>
bool SpinUntil(const Done& done) {
  const auto deadline = std::chrono::steady_clock::now() + ThreadPool::kSpin;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
      CpuRelax();
    }
    if (std::chrono::steady_clock::now() >= deadline) return done();
  }
}
}  // namespace

ThreadPool::ThreadPool(int threads) {
  CAMRL_CHECK(threads >= 1);
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_.store(true);
  }
  start_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
}

std::shared_ptr<ThreadPool> ThreadPool::Shared(int threads) {
  static std::mutex mu;
  static std::map<int, std::weak_ptr<ThreadPool>> pools;
  std::lock_guard<std::mutex> lock(mu);
  std::shared_ptr<ThreadPool> pool = pools[threads].lock();
  if (!pool) {
    pool = std::make_shared<ThreadPool>(threads);
    pools[threads] = pool;
  }
  return pool;
}

void ThreadPool::ParallelFor(int n, const std::function<void(int, int, int)>& fn) {
  const int parts = size();
  if (parts == 1) {
    fn(0, 0, n);
    return;
  }
  std::lock_guard<std::mutex> call(call_mu_);
  job_ = &fn;
  n_ = n;
  pending_.store(parts - 1, std::memory_order_relaxed);
  {
    // Under mu_ so that a worker between its last check and its sleep cannot miss it.
    std::lock_guard<std::mutex> lock(mu_);
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_cv_.notify_all();  // no system call when every worker is still spinning
  int begin, end;
  Range(n, parts, 0, &begin, &end);
  fn(0, begin, end);
  auto done = [this] { return pending_.load(std::memory_order_acquire) == 0; };
  if (!SpinUntil(done)) {
    std::unique_lock<std::mutex> lock(mu_);
    done_cv_.wait(lock, done);
  }
  job_ = nullptr;
}

int AvailableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

void SplitRange(ThreadPool* pool, std::size_t n, std::size_t align, std::size_t min_per_worker,
                const std::function<void(std::size_t, std::size_t)>& fn) {
  const int parts = pool != nullptr ? pool->size() : 1;
  if (parts == 1 || n < min_per_worker * std::size_t(parts)) {
    fn(0, n);
    return;
  }
  auto bound = [&](int w) {
    if (w == parts) return n;
    const std::size_t b = n * std::size_t(w) / std::size_t(parts);
    return b / align * align;
  };
  pool->ParallelFor(parts, [&](int, int begin, int end) {
    for (int w = begin; w < end; ++w) fn(bound(w), bound(w + 1));
  });
}

void ThreadPool::WorkerLoop(int worker) {
  long seen = 0;
  for (;;) {
    auto started = [&] {
      return stop_.load(std::memory_order_relaxed) ||
             generation_.load(std::memory_order_acquire) != seen;
    };
    if (!SpinUntil(started)) {
      std::unique_lock<std::mutex> lock(mu_);
      start_cv_.wait(lock, started);
    }
    if (stop_.load()) return;
    seen = generation_.load(std::memory_order_acquire);
    int begin, end;
    Range(n_, size(), worker, &begin, &end);
    (*job_)(worker, begin, end);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mu_);  // the caller may be between check and sleep
      done_cv_.notify_one();
    }
  }
}

}  // namespace camrl::nn
