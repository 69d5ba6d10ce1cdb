// Queue<T>: the bounded, closable hand-off between two threads of a role (and, in the
// in-process transport, between roles).
//
//   - Push blocks while the queue is full, PushFor at most a timeout; TryPush never
//     blocks. All refuse (false, the item left with the caller) once the queue is closed.
//   - Pop blocks while the queue is empty; PopFor waits at most a timeout. After Close a
//     pop still returns what is left, in order, and reports kClosed only when the queue
//     is empty: closing never loses an item that was accepted.
//   - Close wakes every waiter, pushers and poppers alike, so a thread blocked in a full or
//     empty queue always notices a stop.
//
// Thread safety: every member may be called from any thread.
#ifndef CAMRL_COMMON_QUEUE_H_
#define CAMRL_COMMON_QUEUE_H_

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <utility>

namespace camrl {

enum class PopResult { kItem, kTimeout, kClosed };

template <typename T>
class Queue {
 public:
  // REQUIRES: capacity >= 1.
  explicit Queue(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}
  Queue(const Queue&) = delete;
  Queue& operator=(const Queue&) = delete;

  // Blocks while full. False when the queue is (or becomes) closed; *item is then untouched.
  bool Push(T* item) {
    std::unique_lock<std::mutex> lock(mu_);
    space_cv_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(*item));
    lock.unlock();
    item_cv_.notify_one();
    return true;
  }
  bool Push(T item) { return Push(&item); }

  // As Push, but also false when no slot was freed within `timeout` (then closed() tells
  // the two apart). *item is untouched whenever it returns false.
  template <typename Rep, typename Period>
  bool PushFor(T* item, std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    if (!space_cv_.wait_for(lock, timeout, [&] { return closed_ || items_.size() < capacity_; })) return false;
    if (closed_) return false;
    items_.push_back(std::move(*item));
    lock.unlock();
    item_cv_.notify_one();
    return true;
  }

  // False at once when full or closed; *item is then untouched.
  bool TryPush(T* item) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (closed_ || items_.size() >= capacity_) return false;
      items_.push_back(std::move(*item));
    }
    item_cv_.notify_one();
    return true;
  }

  // Blocks until an item is there (kItem, moved into *out) or the queue is closed and
  // empty (kClosed).
  PopResult Pop(T* out) {
    std::unique_lock<std::mutex> lock(mu_);
    item_cv_.wait(lock, [&] { return closed_ || !items_.empty(); });
    return TakeLocked(&lock, out);
  }

  // As Pop, but kTimeout when nothing came within `timeout`.
  template <typename Rep, typename Period>
  PopResult PopFor(T* out, std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    if (!item_cv_.wait_for(lock, timeout, [&] { return closed_ || !items_.empty(); })) return PopResult::kTimeout;
    return TakeLocked(&lock, out);
  }

  // Refuses every later push and wakes every waiter. Idempotent.
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      closed_ = true;
    }
    item_cv_.notify_all();
    space_cv_.notify_all();
  }

  bool closed() const {
    std::lock_guard<std::mutex> lock(mu_);
    return closed_;
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mu_);
    return items_.size();
  }
  std::size_t capacity() const { return capacity_; }

 private:
  PopResult TakeLocked(std::unique_lock<std::mutex>* lock, T* out) {
    if (items_.empty()) return PopResult::kClosed;  // only reached when closed
    *out = std::move(items_.front());
    items_.pop_front();
    lock->unlock();
    space_cv_.notify_one();
    return PopResult::kItem;
  }

  const std::size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable item_cv_;   // poppers: an item arrived, or closed
  std::condition_variable space_cv_;  // pushers: a slot was freed, or closed
  std::deque<T> items_;               // guarded by mu_
  bool closed_ = false;               // guarded by mu_
};

}  // namespace camrl

#endif  // CAMRL_COMMON_QUEUE_H_
