// The replay server's ports: how chunks and sample requests reach it and where its flow
// state, stats and stop come from. The server (replay_server.h) is written against these
// alone; replay/dds_ports.cc implements them over DDS (`camrl replay`), replay/inproc_ports.cc
// over the in-process hub's Queue<T>s (`camrl run --in-process`, tests).
#ifndef CAMRL_REPLAY_REPLAY_PORTS_H_
#define CAMRL_REPLAY_REPLAY_PORTS_H_

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "common/messages/messages.h"

namespace camrl::replay {

using StatValues = std::vector<std::pair<std::string, double>>;

// Actors' chunks in. The source owns the delivering thread.
class ChunkSource {
 public:
  using Handler = std::function<void(transport::TrajectoryChunk&& chunk)>;
  virtual ~ChunkSource() = default;
  // Starts delivering every chunk to `handler`, one at a time, in arrival order, on one
  // thread. While the handler blocks nothing more is taken (that is the back-pressure the
  // actors feel). REQUIRES: called once.
  virtual Status Start(Handler handler) = 0;
  // Stops delivering and joins the delivering thread; a blocked handler must be released
  // first. Idempotent; a source never started stops at once.
  virtual void Stop() = 0;
  // Actors still connected: at a stop the server takes chunks until this is 0 (or its
  // drain timeout passes).
  virtual int connected_writers() const = 0;
};

// The learner's sample requests in, batches out.
class SampleService {
 public:
  // Fills *reply for the request (it may block, awaiting the rate limiter); OK sends it,
  // anything else sends nothing for that request.
  using Handler = std::function<Status(const transport::SampleRequest& request, transport::SampleBatch* reply)>;
  virtual ~SampleService() = default;
  // REQUIRES: called once.
  virtual Status Start(Handler handler) = 0;
  // As ChunkSource::Stop.
  virtual void Stop() = 0;
  // Counters for the stats ("sample_requests", ...).
  virtual StatValues Counters() const = 0;
};

// Flow state and stats out, stop in.
class ReplayLink {
 public:
  virtual ~ReplayLink() = default;
  // Stamps the state's sequence and issue time and hands it to every actor. Called from
  // one thread.
  virtual Status PublishFlow(transport::FlowState state) = 0;
  virtual std::uint64_t flow_published() const = 0;
  virtual Status PublishStats(const StatValues& values) = 0;
  // A stop for the whole experiment (from the learner, or an operator).
  virtual bool stop_requested() const = 0;
  virtual std::string stop_reason() const = 0;
};

// What the server is wired to; every pointer must outlive it.
struct ReplayPorts {
  ChunkSource* chunks = nullptr;
  SampleService* samples = nullptr;
  ReplayLink* link = nullptr;
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_REPLAY_PORTS_H_
