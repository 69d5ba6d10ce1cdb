// A small pool of worker threads for splitting a batch loop (the conv blocks' per-sample
// loops, the optimizer's element loops). The calling thread is worker 0; the others are
// started in the constructor and joined in the destructor, so an update creates no thread.
//
// An update hands work to the pool a few dozen times, each a fraction of a millisecond, so
// a condition-variable wake-up per hand-off (tens of microseconds on a loaded machine)
// would eat the gain: workers and the caller first spin for a bounded time (kSpin) on an
// atomic, and only then sleep. One ParallelFor runs at a time; concurrent callers take
// turns.
#ifndef CAMRL_COMMON_NN_THREAD_POOL_H_
#define CAMRL_COMMON_NN_THREAD_POOL_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace camrl::nn {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);  // REQUIRES: threads >= 1
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // The process's pool of `threads` threads, made on first use and shared by every
  // network that asks for the same count (a learner's online and target networks), so
  // a process has one set of workers however many networks it builds. Kept while any
  // user holds it.
  static std::shared_ptr<ThreadPool> Shared(int threads);

  // How long an idle worker (or a caller waiting for its workers) spins before it sleeps.
  static constexpr std::chrono::microseconds kSpin{200};

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Splits [0, n) into size() contiguous ranges (worker w gets the w-th, the same split
  // for the same n every time) and runs fn(worker, begin, end) for each, returning when
  // all are done. fn must not call ParallelFor on the same pool.
  void ParallelFor(int n, const std::function<void(int, int, int)>& fn);

 private:
  void WorkerLoop(int worker);

  std::mutex call_mu_;  // one ParallelFor at a time
  std::mutex mu_;       // sleeping and waking
  std::condition_variable start_cv_, done_cv_;
  std::atomic<long> generation_{0};  // bumped once per ParallelFor
  std::atomic<int> pending_{0};      // workers still running the current job
  std::atomic<bool> stop_{false};
  // Written before generation_ is bumped, read after it is seen (release / acquire).
  const std::function<void(int, int, int)>* job_ = nullptr;
  int n_ = 0;
  std::vector<std::thread> workers_;
};

// Cores this process may run on (its CPU affinity mask; the hardware count if that cannot
// be read), at least 1.
int AvailableCores();

// Runs fn(begin, end) over [0, n) split into one range per worker of `pool` (null: the
// whole range on the calling thread), each range boundary a multiple of `align` elements,
// so that element-wise passes over aligned buffers take the same vector path whatever the
// split. Ranges under `min_per_worker` elements are not worth a hand-off and run on the
// caller.
void SplitRange(ThreadPool* pool, std::size_t n, std::size_t align, std::size_t min_per_worker,
                const std::function<void(std::size_t, std::size_t)>& fn);

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_THREAD_POOL_H_
