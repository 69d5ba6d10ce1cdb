// Trajectory chunks, actor -> replay (topic "camrl_chunk"): RELIABLE + KEEP_ALL with
// bounded resource limits on both sides, so nothing is ever dropped. When the replay is
// slower than the actors its reader stops taking, its history fills, and the actors'
// writes block: ChunkWriter::Write retries each timed-out dds_write (counting it as
// back-pressure) instead of losing the chunk.
#ifndef CAMRL_COMMON_TRANSPORT_CHUNK_CHANNEL_H_
#define CAMRL_COMMON_TRANSPORT_CHUNK_CHANNEL_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

#include "common/status.h"
#include "common/messages/messages.h"
#include "common/transport/participant.h"

namespace camrl::transport {

struct ChunkWriterOptions {
  std::uint32_t actor_id = 0;  // stamped on every chunk
  // How long one dds_write may block on a full reader before it returns TIMEOUT and is
  // retried (counted in write_timeouts).
  std::chrono::milliseconds max_blocking_time{2000};
  // Give up with DeadlineExceeded after this many timed-out attempts (0 = never give up;
  // only `cancel` ends the wait).
  int max_attempts = 0;
  // Writer-side history bound, in chunks (KEEP_ALL + resource_limits.max_samples).
  int max_queued_chunks = 64;
};

// Thread safety: Write may be called from one thread at a time; counters() from any.
class ChunkWriter {
 public:
  struct Counters {
    std::uint64_t chunks_written = 0;
    std::uint64_t write_timeouts = 0;  // back-pressure events (each retried)
    std::uint64_t blocked_ns = 0;      // time spent inside writes that timed out
  };

  static StatusOr<std::unique_ptr<ChunkWriter>> Create(const Participant& participant,
                                                       const ChunkWriterOptions& options);
  ~ChunkWriter();

  // Publishes `*chunk`, setting its actor_id and its sequence number (0, 1, 2, ...).
  // Blocks while the replay pushes back. Returns Cancelled when *cancel becomes true
  // (checked between attempts), DeadlineExceeded after max_attempts timeouts, Internal on
  // any other DDS failure. Does not validate: the receiver does (validate.h).
  Status Write(TrajectoryChunk* chunk, const std::atomic<bool>* cancel = nullptr);

  // True once at least one replay reader is matched (data written before that is only
  // kept for late joiners up to the history bound; call this first).
  bool WaitForReader(std::chrono::milliseconds timeout);

  // Waits until every chunk written so far is acknowledged by the matched readers (call
  // before exiting so nothing in flight is lost). DeadlineExceeded after `timeout`.
  Status Flush(std::chrono::milliseconds timeout);

  Counters counters() const;

  struct Impl;

 private:
  explicit ChunkWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct ChunkReaderOptions {
  // Reader-side history bound, in chunks. Smaller = back-pressure reaches actors sooner.
  int max_queued_chunks = 64;
};

// Replay side. Owns a thread that waits on the reader (waitset) and hands each chunk to
// `handler`, one at a time, in arrival order. While `handler` blocks (e.g. awaiting the
// rate limiter), nothing more is taken, which is what pushes back on the actors. The
// handler must not throw; it validates the chunk itself (validate.h).
class ChunkReader {
 public:
  using Handler = std::function<void(TrajectoryChunk&& chunk)>;

  static StatusOr<std::unique_ptr<ChunkReader>> Create(const Participant& participant,
                                                       const ChunkReaderOptions& options,
                                                       Handler handler);
  // Stops and joins the thread. A handler that is blocked must be released first (cancel
  // what it waits on), or the destructor waits for it.
  ~ChunkReader();

  std::uint64_t chunks_taken() const;
  int matched_writers() const;

  struct Impl;

 private:
  explicit ChunkReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_CHUNK_CHANNEL_H_
