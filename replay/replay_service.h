// ReplayService: the process behind `camrl replay`. Glues the DDS-free core (ReplayTable +
// RateLimiter) to the transport:
//  - a ChunkReader thread validates each chunk (rejects are counted by reason and never
//    crash the service), waits for the rate limiter to allow the insert and inserts it.
//    While it waits it takes nothing more from DDS, so reliable KEEP_ALL flow control
//    pushes back on the actors instead of dropping their data;
//  - a SampleServer thread answers sample requests once the limiter allows them, writing
//    the sampled frames straight into the reply's buffers;
//  - Run() publishes the "replay" stats every replay.stats_every_s seconds and returns on
//    the caller's stop flag (SIGINT/SIGTERM) or a stop on the control topic;
//  - with replay.snapshot_path set, the table is restored from it at start-up when the file
//    exists, saved every replay.snapshot_every_s seconds (0 = never) and at a clean stop.
#ifndef CAMRL_REPLAY_REPLAY_SERVICE_H_
#define CAMRL_REPLAY_REPLAY_SERVICE_H_

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "idl/config.pb.h"

namespace camrl::replay {

class ReplayService {
 public:
  // Joins DDS domain config.domain_id() in partition config.name() and starts the reader
  // and server threads.
  static StatusOr<std::unique_ptr<ReplayService>> Create(const ExperimentConfig& config);
  ~ReplayService();

  // Blocks until *stop becomes true or a stop arrives on the control topic, publishing
  // stats periodically; then stops the threads. Returns OK on a clean stop.
  Status Run(const std::atomic<bool>* stop);

  // Counters and gauges, as published on the stats topic ("chunks_received", ...).
  std::vector<std::pair<std::string, double>> Stats() const;

  struct Impl;

 private:
  explicit ReplayService(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_REPLAY_SERVICE_H_
