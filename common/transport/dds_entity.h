// INTERNAL to common/transport (includes DDS headers): RAII owners for Cyclone entities
// and QoS objects, the single conversion of DDS return codes to Status, and the waitset
// loop every reader thread runs. Never include this outside common/transport.
#ifndef CAMRL_COMMON_TRANSPORT_DDS_ENTITY_H_
#define CAMRL_COMMON_TRANSPORT_DDS_ENTITY_H_

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "common/status.h"

namespace camrl::transport {

// OK for rc >= 0, else a status "what: <dds error text>" (TIMEOUT -> DeadlineExceeded).
Status DdsStatus(dds_return_t rc, const std::string& what);

// Move-only owner of a dds_entity_t; deletes it (and its children) on destruction.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(Entity&& o) noexcept : handle_(o.handle_) { o.handle_ = 0; }
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      Reset();
      handle_ = o.handle_;
      o.handle_ = 0;
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity() { Reset(); }

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  void Reset();

 private:
  dds_entity_t handle_ = 0;
};

// Wraps a created handle: an Entity, or the error status naming `what`.
StatusOr<Entity> MakeEntity(dds_entity_t handle, const std::string& what);

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

// RELIABLE + KEEP_ALL, resource_limits.max_samples = max_samples (bounded memory; a full
// reader blocks writers for up to max_blocking, then dds_write returns TIMEOUT).
Qos ReliableKeepAllQos(std::chrono::milliseconds max_blocking, int max_samples);
// RELIABLE + KEEP_LAST depth, optionally TRANSIENT_LOCAL.
Qos ReliableKeepLastQos(int depth, bool transient_local);

// Publication / subscription matched counts (0 on error).
int MatchedReaders(dds_entity_t writer);
int MatchedWriters(dds_entity_t reader);
// Polls until `count()` >= 1 or timeout.
bool WaitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout);

// A thread blocked in a waitset on a reader's read condition (any sample state) and a
// guard condition for stopping. Calls on_data() each time data is available; on_data
// takes what it wants (taking nothing makes it spin: take at least one sample).
class ReaderLoop {
 public:
  ReaderLoop() = default;
  ~ReaderLoop() { Stop(); }
  ReaderLoop(const ReaderLoop&) = delete;
  ReaderLoop& operator=(const ReaderLoop&) = delete;

  Status Start(dds_entity_t participant, dds_entity_t reader, std::function<void()> on_data);
  // Wakes the thread and joins it. Idempotent.
  void Stop();
  bool stopping() const { return stop_.load(); }
  const std::atomic<bool>* stop_flag() const { return &stop_; }

 private:
  Entity waitset_, read_condition_, guard_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_DDS_ENTITY_H_
