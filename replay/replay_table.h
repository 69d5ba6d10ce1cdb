// ReplayTable: the bounded ring buffer of transitions behind `camrl replay`. DDS-free.
//
// Each frame is stored once, as uint8: a chunk of n steps brings n + 1 frames, and its
// transitions point at consecutive frames (transition i = frame i -> frame i + 1), so
// consecutive transitions share frames. Frames live in their own ring; inserting evicts
// the oldest transitions first, both to keep at most `capacity` transitions and so that
// no live transition ever points at a frame being overwritten.
//
// The frame ring holds capacity + 2 * ceil(capacity / max_chunk_steps) + max_chunk_steps + 1
// frames: enough for `capacity` transitions as long as chunks average >= K/2 steps; with
// shorter chunks (short episodes) fewer transitions fit, never wrong ones.
//
// Sampling is uniform over the live transitions with a seedable RNG and writes frames
// straight into the caller's SampleBatch buffers. The whole state is plain arrays plus a
// few counters, saved to and restored from a file by SaveSnapshot/RestoreSnapshot
// (replay_snapshot.cc).
//
// Thread safety: all methods are thread-safe (one mutex; a 32-batch sample copies ~0.8 MB).
#ifndef CAMRL_REPLAY_REPLAY_TABLE_H_
#define CAMRL_REPLAY_REPLAY_TABLE_H_

#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/messages/messages.h"

namespace camrl::replay {

struct ReplayTableOptions {
  std::uint32_t capacity = 10000;   // transitions kept (paper: 10,000)
  int max_chunk_steps = 10;         // chunk length K (sizes the frame ring)
  std::uint32_t action_dim = 0;     // 0 = discrete actions, else continuous dimension
  std::uint64_t seed = 7;           // sampler RNG seed
};

class ReplayTable {
 public:
  struct Counters {
    std::uint64_t inserted = 0;  // transitions ever inserted
    std::uint64_t evicted = 0;   // transitions evicted
    std::uint64_t sampled = 0;   // transitions ever sampled
  };

  static StatusOr<std::unique_ptr<ReplayTable>> Create(const ReplayTableOptions& options);

  // Inserts every transition of `chunk`, evicting the oldest as needed.
  // REQUIRES: chunk passed transport::ValidateChunk for this table's action kind and K
  // (checked: a mismatching chunk is an InvalidArgument, nothing inserted).
  Status Insert(const transport::TrajectoryChunk& chunk);

  // Draws `batch` transitions uniformly (with replacement) into *out, resized for them.
  // FailedPrecondition when the table is empty.
  Status Sample(std::uint32_t batch, transport::SampleBatch* out);

  // Writes the whole state (live transitions, the frames they use, counters, RNG) to
  // `path` atomically (temp file + fsync + rename). Inserts and samples wait meanwhile.
  Status SaveSnapshot(const std::string& path) const;
  // The same in two steps, so a caller can capture its own state (`extra`, e.g. the chunk
  // ledger) at the same instant as the table: EncodeSnapshot holds the table's mutex
  // while it copies; WriteSnapshotFile does the file work without it.
  std::string EncodeSnapshot(const std::string& extra) const;
  static Status WriteSnapshotFile(const std::string& path, const std::string& data);
  // Replaces the state with a snapshot written by SaveSnapshot for a table with the same
  // capacity, chunk length and action_dim; *extra (if given) receives the caller's state
  // saved with it. DataLoss on a truncated/corrupt file, InvalidArgument on mismatching
  // options; the table is unchanged on error.
  Status RestoreSnapshot(const std::string& path, std::string* extra = nullptr);

  std::uint64_t size() const;
  std::uint32_t capacity() const { return options_.capacity; }
  std::uint64_t frame_capacity() const { return frame_capacity_; }
  Counters counters() const;

 private:
  struct Transition {
    std::uint64_t obs_frame;  // frame id; next observation is obs_frame + 1
    std::int32_t action;
    float reward;
    std::uint8_t terminal;
  };

  explicit ReplayTable(const ReplayTableOptions& options);
  std::uint8_t* FrameSlot(std::uint64_t frame_id);
  const std::uint8_t* FrameSlot(std::uint64_t frame_id) const;

  const ReplayTableOptions options_;
  const std::uint64_t frame_capacity_;
  mutable std::mutex mu_;
  // All guarded by mu_. Ids are monotonic; slot = id % ring size.
  std::vector<std::uint8_t> frames_;        // frame_capacity_ * kFrameBytes
  std::uint64_t next_frame_ = 0;            // id of the next frame written
  std::vector<Transition> transitions_;     // capacity
  std::vector<float> continuous_actions_;   // capacity * action_dim
  std::uint64_t begin_ = 0, end_ = 0;       // live transition ids [begin_, end_)
  std::mt19937_64 rng_;
  Counters counters_;
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_REPLAY_TABLE_H_
