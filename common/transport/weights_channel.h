// Network weights, learner -> actors (topic "camrl_weights"): RELIABLE + TRANSIENT_LOCAL +
// KEEP_LAST 1 on both sides, so a subscriber that starts late receives the newest version
// at once, and a slow subscriber skips straight to the newest (latest wins).
#ifndef CAMRL_COMMON_TRANSPORT_WEIGHTS_CHANNEL_H_
#define CAMRL_COMMON_TRANSPORT_WEIGHTS_CHANNEL_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

#include "common/status.h"
#include "common/messages/messages.h"
#include "common/transport/participant.h"

namespace camrl::transport {

// Thread safety: Publish from one thread at a time.
class WeightsPublisher {
 public:
  static StatusOr<std::unique_ptr<WeightsPublisher>> Create(const Participant& participant);
  ~WeightsPublisher();

  // Sets weights->checksum = PayloadChecksum(payload) and publishes. Versions should increase;
  // subscribers ignore anything not newer than what they hold. Never blocks for long:
  // KEEP_LAST 1 replaces an unacknowledged older version.
  Status Publish(Weights* weights);

  int matched_subscribers() const;

  struct Impl;

 private:
  explicit WeightsPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct WeightsSubscriberOptions {
  // Architecture the subscriber's network has (the NN engine's signature hash); weights
  // with another hash are rejected and counted. 0 accepts any.
  std::uint64_t expected_architecture_hash = 0;
  std::size_t max_payload_bytes = std::size_t{256} << 20;
  // Called on the subscriber's thread right after a newer version became available to
  // PollNewer (e.g. to wake an actor loop, or to time delivery). Must be quick and must not
  // call back into this subscriber. Optional.
  std::function<void(const Weights&)> on_new_version;
};

// Owns a thread that takes and validates incoming weights and keeps only the newest.
// Poll/Wait are cheap and may be called from any thread.
class WeightsSubscriber {
 public:
  struct Counters {
    std::uint64_t received = 0;  // valid versions taken (older ones superseded in DDS not counted)
    std::uint64_t rejected = 0;  // failed ValidateWeights (bad checksum, architecture, size)
    std::uint64_t stale = 0;     // not newer than the one held
  };

  static StatusOr<std::unique_ptr<WeightsSubscriber>> Create(
      const Participant& participant, const WeightsSubscriberOptions& options);
  ~WeightsSubscriber();

  // Non-blocking: the newest weights if their version is > have_version, else nullptr.
  std::shared_ptr<const Weights> PollNewer(std::uint64_t have_version) const;

  // Blocks up to `timeout` for a version > have_version; nullptr on timeout.
  std::shared_ptr<const Weights> WaitForNewer(std::uint64_t have_version,
                                              std::chrono::milliseconds timeout) const;

  Counters counters() const;
  // The last validation failure ("" if none), for logs.
  std::string last_rejection() const;

  struct Impl;

 private:
  explicit WeightsSubscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_WEIGHTS_CHANNEL_H_
