// The actor loop's ports: where its chunks go, where weights and the replay's admission
// come from, where its stats go (and the other roles' stats it reads the global step
// from), and what tells it to stop. The loop (actor.h) is written against these alone;
// actor/dds_ports.cc implements them over DDS (`camrl actor`), actor/inproc_ports.cc over
// the in-process hub's Queue<T>s (`camrl run --in-process`, tests).
#ifndef CAMRL_ACTOR_ACTOR_PORTS_H_
#define CAMRL_ACTOR_ACTOR_PORTS_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "common/messages/messages.h"

namespace camrl::actor {

// Chunks out, to the replay. Called from the actor's loop thread only.
class ChunkSink {
 public:
  struct Counters {
    std::uint64_t chunks_written = 0;
    std::uint64_t write_timeouts = 0;  // back-pressure events (each retried)
  };
  virtual ~ChunkSink() = default;
  // True once a replay is there to take chunks; false after `timeout` without one.
  virtual bool WaitForReader(std::chrono::milliseconds timeout) = 0;
  // Hands *chunk over, setting its actor_id and its sequence number (0, 1, 2, ...). Blocks
  // while the replay pushes back; Cancelled when *cancel becomes true.
  virtual Status Write(transport::TrajectoryChunk* chunk, const std::atomic<bool>* cancel) = 0;
  // Waits until the replay has taken every chunk written so far; DeadlineExceeded after
  // `timeout`.
  virtual Status Flush(std::chrono::milliseconds timeout) = 0;
  virtual Counters counters() const = 0;
};

// The learner's newest weights, validated (checksum, architecture, size) before they are
// offered. Thread-safe.
class WeightsSource {
 public:
  struct Counters {
    std::uint64_t received = 0;  // valid versions taken
    std::uint64_t rejected = 0;  // failed validation
  };
  virtual ~WeightsSource() = default;
  // Non-blocking: the newest weights if their version is > have_version, else nullptr.
  virtual std::shared_ptr<const transport::Weights> PollNewer(std::uint64_t have_version) const = 0;
  // Blocks up to `timeout` for a version > have_version; nullptr on timeout.
  virtual std::shared_ptr<const transport::Weights> WaitForNewer(std::uint64_t have_version,
                                                                 std::chrono::milliseconds timeout) const = 0;
  virtual Counters counters() const = 0;
};

// The replay's flow admission as the actor sees it (flow_channel.h says why it exists).
class FlowGate {
 public:
  struct Counters {
    std::uint64_t blocked_ns = 0;  // time spent blocked in WaitUntilAccepting
    std::uint64_t bypassed = 0;    // returned true although the replay said "not accepting"
  };
  virtual ~FlowGate() = default;
  // True when the replay admits a chunk now; otherwise blocks until it does (true) or
  // `timeout` passes (false: call again, checking for stop in between). A replay that is
  // not there (or silent) never holds an actor.
  virtual bool WaitUntilAccepting(std::chrono::milliseconds timeout) = 0;
  virtual Counters counters() const = 0;
};

// This actor's stats out; the other roles' newest stats in (the global step).
class StatsPort {
 public:
  virtual ~StatsPort() = default;
  virtual Status Publish(const std::vector<std::pair<std::string, double>>& values) = 0;
  virtual std::vector<transport::RoleStats> Latest() const = 0;
};

// A stop for the whole experiment. Thread-safe.
class StopToken {
 public:
  virtual ~StopToken() = default;
  virtual bool stop_requested() const = 0;
  // Blocks up to `timeout`; true if a stop was requested.
  virtual bool WaitForStop(std::chrono::milliseconds timeout) const = 0;
};

// What the loop is wired to; every pointer must outlive the loop.
struct ActorPorts {
  ChunkSink* chunks = nullptr;
  WeightsSource* weights = nullptr;
  FlowGate* flow = nullptr;
  StatsPort* stats = nullptr;
  StopToken* stop = nullptr;
};

}  // namespace camrl::actor

#endif  // CAMRL_ACTOR_ACTOR_PORTS_H_
