// ReplayServer: the replay's service logic over its ports (replay_ports.h), knowing
// nothing of the transport. Around the DDS-free table (ReplayTable + RateLimiter):
//  - the chunk source's thread validates each chunk (rejects are counted by reason and
//    never crash the server) and pushes it into the bounded staging Queue, returning at
//    once;
//  - an inserter thread pops staged chunks, waits for the rate limiter to allow each
//    insert and inserts it;
//  - a flow thread publishes the admission state through the link when it changes and
//    every ReplayServerOptions::flow_heartbeat: accepting = staged chunks below the low
//    watermark AND the limiter admits one chunk. Actors write only while accepting, so
//    the staging queue does not fill.
//    Why not simply block the chunk source: over DDS (Cyclone 0.10) all remote data of a
//    process is delivered on ONE thread, which retries forever on a full KEEP_ALL reader,
//    so a blocked chunk reader would also stall sample requests and stop (inserts wait for
//    samples, samples wait for inserts: deadlock). Only when staging is full does the
//    source's thread block (the last-resort back-pressure, counted as staging_full_waits);
//  - the sample service's thread answers sample requests once the limiter allows them,
//    writing the sampled frames straight into the reply's buffers;
//  - Run() publishes the "replay" stats every replay.stats_every_s seconds and returns on
//    the caller's stop flag (SIGINT/SIGTERM) or a stop through the link;
//  - with replay.snapshot_path set, the table, its sampler RNG, the rate limiter's
//    inserted/sampled counts and the chunk ledger are restored from it at start-up when
//    the file exists (sampling resumes at once when the restored table allows it), saved
//    every replay.snapshot_every_s seconds (0 = never) and at a clean stop (SIGTERM too);
//  - at a stop, inserts stop waiting for the limiter; chunks still arriving are taken
//    until no actor is connected (or drain_timeout), and the inserter drains the staging
//    queue after it is closed, so what was staged is in the final snapshot;
//  - every chunk is accounted for per actor (chunk_ledger.h): stored, rejected, discarded
//    at stop, or lost (sequence numbers that never arrived, e.g. taken by a replay process
//    that died after its last snapshot); see ReplayServerOptions::accounting_path.
#ifndef CAMRL_REPLAY_REPLAY_SERVER_H_
#define CAMRL_REPLAY_REPLAY_SERVER_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "idl/config.pb.h"
#include "replay/replay_ports.h"

namespace camrl::replay {

struct ReplayServerOptions {
  // Bound of the staging queue between the chunk source and the inserter, in chunks
  // (each up to (K + 1) * 12 KiB: 512 chunks of K = 10 are ~70 MB).
  int staging_chunks = 512;
  // Flow control says "accepting" only while fewer chunks than this are staged;
  // 0 = staging_chunks / 4. The rest of the queue absorbs the actors' reaction time.
  int low_watermark = 0;
  // The flow state is republished at least this often even when unchanged.
  std::chrono::milliseconds flow_heartbeat{100};
  // JSON file of the chunk accounting (chunk_ledger.h), rewritten atomically about every
  // stats period, at every snapshot and at stop; "" = none.
  std::string accounting_path;
  // At a stop, chunks still arriving are taken until no actor is connected any more
  // or this much time has passed; everything staged is then inserted without waiting for
  // the rate limiter (it is in the final snapshot).
  std::chrono::milliseconds drain_timeout{3000};
  // A status line on stdout this often (table size, inserted, sampled, the staging queue now
  // and its largest since the previous line), so a run's log keeps the queue's history;
  // 0 = none.
  std::chrono::milliseconds status_every{30000};
};

class RateLimiter;

// The admission rule of the flow state, besides "not stopping": fewer than low_watermark
// chunks staged, and the limiter admits one more chunk of max_steps transitions or, with
// counts_staged (replay.flow_counts_staged), every staged chunk and one more. Exposed for
// tests.
bool FlowAdmits(const RateLimiter& limiter, std::size_t staged, std::size_t low_watermark, int max_steps,
                bool counts_staged);

class ReplayServer {
 public:
  // Builds the table and the limiter (restoring replay.snapshot_path when it exists), then
  // starts the inserter and flow threads and the ports' delivery. `ports` must outlive
  // the server.
  static StatusOr<std::unique_ptr<ReplayServer>> Create(const ExperimentConfig& config,
                                                        const ReplayServerOptions& options, ReplayPorts ports);
  ~ReplayServer();

  // Blocks until *stop becomes true or the link says stop, publishing stats periodically;
  // then drains and stops the threads. Chunks still staged then are inserted without
  // waiting for the rate limiter (only a chunk the table refuses is discarded and
  // counted, chunks_discarded_at_stop), so received = stored + rejected + staged +
  // discarded always holds. Returns OK on a clean stop.
  Status Run(const std::atomic<bool>* stop);

  // Counters and gauges, as published in the stats ("chunks_received", ...).
  StatValues Stats() const;

  struct Impl;

 private:
  explicit ReplayServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_REPLAY_SERVER_H_
