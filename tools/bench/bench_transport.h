// `camrl bench transport`: measured figures of the DDS layer on this machine.
//  - ingest: N writer processes (as separate actors would be) publish K-step trajectory chunks (K + 1 frames each) as fast as the reader lets
//    them into a replay-like reader (validate + copy every frame into a ring), zero loss
//    checked by count and sequence; ddsperf (cyclonedds-tools) is run as a child process
//    pair for the same message size in the same run to give the ceiling;
//    and, in the same rounds, the same writers waiting for each chunk's acknowledgement before
//    the next (what replay.flow_counts_staged makes actors do): acked chunks/s and the
//    write-to-ack time (p50/p99), the cost of that option;
//  - weights: a weights payload (the CLI uses the real serialised DDQN network) broadcast to
//    1, 4 and 8 subscriber processes, publish -> validated
//    and available in each subscriber (p50/p99);
//  - sampling: request -> reply round trip of a batch-32 sample (one in flight), and the
//    batch rate with two in flight.
#ifndef CAMRL_TOOLS_BENCH_BENCH_TRANSPORT_H_
#define CAMRL_TOOLS_BENCH_BENCH_TRANSPORT_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/status.h"

namespace camrl::transport {

struct BenchTransportOptions {
  int domain_id = -1;          // -1: 150 + pid % 70
  double ingest_seconds = 3;   // duration of one ingest run (and of ddsperf's)
  int ingest_rounds = 3;       // ours and ddsperf alternate this many times; medians reported
  int writers = 1;             // writer processes (1 = the same one stream ddsperf measures)
  int chunk_length = 10;       // K steps per chunk -> K + 1 frames per message
  bool run_ddsperf = true;
  bool run_acked = true;       // with the ingest: the acknowledged-write rounds
  bool run_ingest = true, run_weights = true, run_sampling = true;  // which parts to run
  std::size_t weights_bytes = 1200000;
  int weights_rounds = 40;     // publications per subscriber count
  int sample_rounds = 300;     // request/reply round trips
  int sample_batch = 32;
  // Prepended to the argv of every helper process and of ddsperf's publisher, e.g.
  // {"ip", "netns", "exec", "B"}: writers, weight subscribers and the sample server then run
  // in another network namespace (another "host"), while the reader/publisher/requester stays
  // here (deploy/bench_netns.sh). Empty: all on this host.
  std::vector<std::string> child_prefix;
};

struct BenchTransportResult {
  std::size_t message_bytes = 0;      // serialised chunk payload (frames + steps)
  double frames_per_s = 0;            // frames ingested per second
  double chunks_per_s = 0;
  std::uint64_t chunks_written = 0;
  std::uint64_t lost = 0;             // written but not received, plus sequence gaps
  std::uint64_t write_timeouts = 0;   // back-pressure events
  double ddsperf_msgs_per_s = 0;      // 0 when ddsperf was not run or failed
  std::string ddsperf_note;           // why ddsperf gave no figure
  double acked_chunks_per_s = 0;      // each writer waits for an ack per chunk (0: not run)
  double ack_p50_ms = 0, ack_p99_ms = 0;  // write call to acknowledgement, slowest writer
  std::map<int, double> weights_p50_ms, weights_p99_ms;  // by subscriber count
  std::map<int, double> weights_publish_p50_ms;          // time inside Publish (sender side)
  double sample_rtt_p50_ms = 0, sample_rtt_p99_ms = 0;
  double sample_batches_per_s = 0;    // two requests in flight
};

StatusOr<BenchTransportResult> RunBenchTransport(const BenchTransportOptions& options);

// The helper processes the benchmark starts as `camrl bench transport --child ROLE
// --child-arg ...` (role "writer", "weights-sub" or "sample-server"), so traffic crosses
// process boundaries as between real actors instead of taking Cyclone's in-process path.
Status RunBenchTransportChild(const std::string& role, const std::vector<std::string>& args);

}  // namespace camrl::transport

#endif  // CAMRL_TOOLS_BENCH_BENCH_TRANSPORT_H_
