#include "common/nn/thread_pool.h"

#include "common/status.h"

namespace camrl::nn {

namespace {
void Range(int n, int parts, int w, int* begin, int* end) {
  *begin = static_cast<int>(static_cast<long>(n) * w / parts);
  *end = static_cast<int>(static_cast<long>(n) * (w + 1) / parts);
}
}  // namespace

ThreadPool::ThreadPool(int threads) {
  CAMRL_CHECK(threads >= 1);
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::ParallelFor(int n, const std::function<void(int, int, int)>& fn) {
  const int parts = size();
  if (parts == 1) {
    fn(0, 0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_ = &fn;
    n_ = n;
    pending_ = parts - 1;
    ++generation_;
  }
  start_cv_.notify_all();
  int begin, end;
  Range(n, parts, 0, &begin, &end);
  fn(0, begin, end);
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [this] { return pending_ == 0; });
  job_ = nullptr;
}

void ThreadPool::WorkerLoop(int worker) {
  long seen = 0;
  for (;;) {
    const std::function<void(int, int, int)>* job;
    int n;
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
      n = n_;
    }
    int begin, end;
    Range(n, size(), worker, &begin, &end);
    (*job)(worker, begin, end);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

}  // namespace camrl::nn
