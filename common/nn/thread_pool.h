// A small owned pool of worker threads for splitting a batch loop (the conv blocks' per-
// sample loops). The calling thread is worker 0; the others are started in the
// constructor and joined in the destructor. One ParallelFor runs at a time.
#ifndef CAMRL_COMMON_NN_THREAD_POOL_H_
#define CAMRL_COMMON_NN_THREAD_POOL_H_

#include <condition_variable>
#include <functional>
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

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Splits [0, n) into size() contiguous ranges (worker w gets the w-th) and runs
  // fn(worker, begin, end) for each, returning when all are done. Not reentrant.
  void ParallelFor(int n, const std::function<void(int, int, int)>& fn);

 private:
  void WorkerLoop(int worker);

  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  // Guarded by mu_:
  const std::function<void(int, int, int)>* job_ = nullptr;
  int n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_THREAD_POOL_H_
