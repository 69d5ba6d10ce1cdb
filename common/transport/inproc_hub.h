// InprocHub: what DDS is to the roles when they run as threads of one process (`camrl run
// --in-process`, and tests that need no DDS). It carries the same messages with the same
// promises as the channels (*_channel.h), through Queue<T>s and newest-value slots:
//   - chunks, actors -> replay: one bounded queue (a full queue blocks the writer: the
//     back-pressure a full KEEP_ALL reader gives); each actor can wait until the replay
//     has taken every chunk it wrote (Flush);
//   - sample requests and replies, learner <-> replay: two queues (one learner);
//   - weights, learner -> actors: the newest version only (KEEP_LAST 1);
//   - flow state, replay -> actors: the newest state only;
//   - stats, every role -> every reader: the newest values per (role, id);
//   - stop: one flag with its reason, for everyone.
// The roles' adapters (actor/inproc_ports, replay/inproc_ports, learner/inproc_link) turn
// this into their ports. Thread-safe; it must outlive every adapter.
#ifndef CAMRL_COMMON_TRANSPORT_INPROC_HUB_H_
#define CAMRL_COMMON_TRANSPORT_INPROC_HUB_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/queue.h"
#include "common/messages/messages.h"

namespace camrl::transport {

struct InprocHubOptions {
  // Chunks in transit between the actors and the replay (the DDS reader's history bound).
  std::size_t chunk_queue = 64;
  // Sample requests and replies in transit.
  std::size_t sample_queue = 16;
};

class InprocHub {
 public:
  explicit InprocHub(const InprocHubOptions& options = {});
  InprocHub(const InprocHub&) = delete;
  InprocHub& operator=(const InprocHub&) = delete;

  // --- chunks ---
  Queue<TrajectoryChunk>& chunks() { return chunks_; }
  // An actor's chunk sink attaches at its creation and detaches at its end; the replay
  // drains at a stop until none is attached.
  void AttachWriter();
  void DetachWriter();
  int writers() const;
  // The replay's chunk source says it is taking chunks (true) or has stopped (false).
  void SetReplayUp(bool up);
  bool WaitForReplay(std::chrono::milliseconds timeout) const;
  // The replay has handed actor `actor_id`'s next chunk to its server.
  void ChunkTaken(std::uint32_t actor_id);
  // Waits until `count` chunks of `actor_id` were taken; false after `timeout`.
  bool WaitTaken(std::uint32_t actor_id, std::uint64_t count, std::chrono::milliseconds timeout) const;

  // --- sampling (one learner) ---
  Queue<SampleRequest>& requests() { return requests_; }
  Queue<SampleBatch>& replies() { return replies_; }

  // --- weights ---
  // Stamps weights->checksum, as the DDS publisher does, and keeps a copy as the newest.
  void PublishWeights(Weights* weights);
  std::shared_ptr<const Weights> NewestWeights() const;
  // Blocks up to `timeout` for a version > have_version; nullptr on timeout.
  std::shared_ptr<const Weights> WaitForWeights(std::uint64_t have_version, std::chrono::milliseconds timeout) const;

  // --- flow ---
  // Stamps sequence and issue time; returns the number published so far.
  std::uint64_t PublishFlow(FlowState state);
  std::optional<FlowState> NewestFlow() const;
  // Blocks up to `timeout` until the newest state says accepting or the replay is down;
  // returns what holds then: kAccepting, kNoReplay (no state or the replay is down), or
  // kHeld.
  enum class FlowWait { kAccepting, kNoReplay, kHeld };
  FlowWait WaitUntilAccepting(std::chrono::milliseconds timeout) const;

  // --- stats ---
  void PublishStats(const std::string& role, std::uint32_t id, std::vector<std::pair<std::string, double>> values);
  std::vector<RoleStats> LatestStats() const;

  // --- stop ---
  void RequestStop(const std::string& reason);  // the first reason is kept
  bool stop_requested() const;
  std::string stop_reason() const;
  bool WaitForStop(std::chrono::milliseconds timeout) const;

  // Closes every queue: each blocked thread wakes. For the very end of a run.
  void Close();

 private:
  Queue<TrajectoryChunk> chunks_;
  Queue<SampleRequest> requests_;
  Queue<SampleBatch> replies_;

  mutable std::mutex mu_;
  mutable std::condition_variable cv_;  // any change below
  int writers_ = 0;                     // guarded by mu_
  bool replay_up_ = false;              // guarded by mu_
  std::map<std::uint32_t, std::uint64_t> taken_;  // guarded by mu_
  std::shared_ptr<const Weights> weights_;        // guarded by mu_
  std::optional<FlowState> flow_;                 // guarded by mu_
  std::uint64_t flow_published_ = 0;              // guarded by mu_
  std::map<std::pair<std::string, std::uint32_t>, RoleStats> stats_;  // guarded by mu_
  bool stop_ = false;                             // guarded by mu_
  std::string stop_reason_;                       // guarded by mu_
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_INPROC_HUB_H_
