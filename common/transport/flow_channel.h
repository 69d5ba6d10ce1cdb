// Credit-style flow control, replay -> actors (topic "camrl_flow"): RELIABLE +
// TRANSIENT_LOCAL + KEEP_LAST 1 on both sides, in the experiment's partition.
//
// Why: in Cyclone DDS 0.10 all remote data for a process is delivered by ONE delivery
// thread, and delivery into a full KEEP_ALL reader retries forever. If actors fill the
// replay's chunk reader, every other topic into the replay (sample requests, stop) waits
// behind it. So the replay stages chunks in a bounded queue and tells actors, with this
// topic, when to write; DDS back-pressure remains only the last resort.
//
// The replay publishes whenever `accepting` changes and as a heartbeat (~100 ms).
// Actors call FlowSubscriber::WaitUntilAccepting before each chunk write.
#ifndef CAMRL_COMMON_TRANSPORT_FLOW_CHANNEL_H_
#define CAMRL_COMMON_TRANSPORT_FLOW_CHANNEL_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>

#include "common/status.h"
#include "common/messages/messages.h"
#include "common/transport/participant.h"

namespace camrl::transport {

// staging_capacity >= 1, and a state that says accepting has staged_chunks below the
// capacity (the replay admits only below its low watermark). A subscriber ignores (and
// counts) a state that fails, keeping the previous one.
Status ValidateFlowState(const FlowState& state);

// Thread safety: Publish from one thread at a time.
class FlowPublisher {
 public:
  static StatusOr<std::unique_ptr<FlowPublisher>> Create(const Participant& participant);
  ~FlowPublisher();

  // Stamps state.sequence (next counter value) and state.issued_ns, then publishes. Never
  // blocks for long (KEEP_LAST 1 replaces an unacknowledged older state).
  Status Publish(FlowState state);

  std::uint64_t published() const;
  int matched_subscribers() const;

  struct Impl;

 private:
  explicit FlowPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct FlowSubscriberOptions {
  // A state not refreshed for this long (the replay hung or vanished without its
  // heartbeat) is ignored, so actors fall back to plain DDS back-pressure instead of
  // waiting forever. 0 = never stale.
  std::chrono::milliseconds stale_after{3000};
};

// Owns a thread that keeps the newest flow state. Thread-safe.
class FlowSubscriber {
 public:
  struct Counters {
    std::uint64_t states_received = 0;
    std::uint64_t states_rejected = 0;  // failed ValidateFlowState: ignored
    std::uint64_t waits = 0;       // WaitUntilAccepting calls that had to block
    std::uint64_t timeouts = 0;    // ... and returned false
    std::uint64_t blocked_ns = 0;  // total time spent blocked in WaitUntilAccepting
    // ... returned true although the newest state said "not accepting", because it was
    // stale or no replay writer was matched (the replay's flow thread stalled, or it died).
    std::uint64_t bypassed = 0;
  };

  static StatusOr<std::unique_ptr<FlowSubscriber>> Create(const Participant& participant,
                                                          const FlowSubscriberOptions& options = {});
  ~FlowSubscriber();

  // True at once when the newest state says accepting, when NO state has ever been
  // received (no replay yet, or an old replay without flow control), when no replay writer
  // is matched any more, or when the newest state is stale: a missing replay never
  // deadlocks an actor. Otherwise blocks until an accepting state arrives (true) or
  // `timeout` passes (false; call again, checking for stop in between).
  bool WaitUntilAccepting(std::chrono::milliseconds timeout);

  // The newest state received, if any.
  std::optional<FlowState> Latest() const;
  Counters counters() const;

  struct Impl;

 private:
  explicit FlowSubscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_FLOW_CHANNEL_H_
