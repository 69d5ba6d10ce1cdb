#include "replay/replay_table.h"

#include <cstring>

namespace camrl::replay {

using transport::SampleBatch;
using transport::TrajectoryChunk;

StatusOr<std::unique_ptr<ReplayTable>> ReplayTable::Create(const ReplayTableOptions& o) {
  if (o.capacity < 1) return InvalidArgumentError("replay table: capacity must be >= 1");
  if (o.max_chunk_steps < 1) return InvalidArgumentError("replay table: max_chunk_steps must be >= 1");
  if (o.capacity < static_cast<std::uint32_t>(o.max_chunk_steps)) {
    return InvalidArgumentError("replay table: capacity " + std::to_string(o.capacity) +
                                " is smaller than one chunk of " + std::to_string(o.max_chunk_steps));
  }
  if (o.action_dim > 16) return InvalidArgumentError("replay table: action_dim above 16");
  return std::unique_ptr<ReplayTable>(new ReplayTable(o));
}

ReplayTable::ReplayTable(const ReplayTableOptions& o)
    : options_(o),
      frame_capacity_(std::uint64_t{o.capacity} +
                      2 * ((std::uint64_t{o.capacity} + o.max_chunk_steps - 1) / o.max_chunk_steps) +
                      o.max_chunk_steps + 1),
      frames_(frame_capacity_ * kFrameBytes),
      transitions_(o.capacity),
      continuous_actions_(std::size_t{o.capacity} * o.action_dim),
      rng_(o.seed) {}

std::uint8_t* ReplayTable::FrameSlot(std::uint64_t id) {
  return frames_.data() + (id % frame_capacity_) * kFrameBytes;
}
const std::uint8_t* ReplayTable::FrameSlot(std::uint64_t id) const {
  return frames_.data() + (id % frame_capacity_) * kFrameBytes;
}

Status ReplayTable::Insert(const TrajectoryChunk& chunk) {
  const std::uint64_t n = static_cast<std::uint64_t>(chunk.num_steps());
  if (n == 0 || n > static_cast<std::uint64_t>(options_.max_chunk_steps) ||
      chunk.frames.size() != (n + 1) * kFrameBytes || chunk.action_dim != options_.action_dim ||
      (options_.action_dim == 0 ? chunk.actions.size() != n
                                : chunk.continuous_actions.size() != n * options_.action_dim) ||
      chunk.terminals.size() != n) {
    return InvalidArgumentError("replay table: chunk " + std::to_string(chunk.sequence) + " of actor " +
                                std::to_string(chunk.actor_id) + " does not fit this table (validate it first)");
  }
  std::lock_guard<std::mutex> lock(mu_);
  const std::uint64_t first_frame = next_frame_;
  // After writing frames [first_frame, first_frame + n + 1) the oldest frame still stored
  // is first_frame + n + 1 - frame_capacity_: evict transitions that point below it, and
  // keep at most `capacity` transitions.
  const std::uint64_t end_frame = first_frame + n + 1;
  const std::uint64_t oldest_kept = end_frame > frame_capacity_ ? end_frame - frame_capacity_ : 0;
  while (begin_ < end_ && (end_ - begin_ + n > options_.capacity ||
                           transitions_[begin_ % options_.capacity].obs_frame < oldest_kept)) {
    ++begin_;
    ++counters_.evicted;
  }
  for (std::uint64_t f = 0; f <= n; ++f) {
    std::memcpy(FrameSlot(first_frame + f), chunk.frame(static_cast<int>(f)), kFrameBytes);
  }
  next_frame_ = end_frame;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t slot = end_ % options_.capacity;
    Transition& t = transitions_[slot];
    t.obs_frame = first_frame + i;
    t.action = options_.action_dim == 0 ? chunk.actions[i] : 0;
    t.reward = chunk.rewards[i];
    t.terminal = chunk.terminals[i];
    for (std::uint32_t d = 0; d < options_.action_dim; ++d) {
      continuous_actions_[slot * options_.action_dim + d] = chunk.continuous_actions[i * options_.action_dim + d];
    }
    ++end_;
  }
  counters_.inserted += n;
  return Status::Ok();
}

Status ReplayTable::Sample(std::uint32_t batch, SampleBatch* out) {
  out->Resize(batch, options_.action_dim);
  std::lock_guard<std::mutex> lock(mu_);
  const std::uint64_t size = end_ - begin_;
  if (size == 0) return FailedPreconditionError("replay table is empty");
  std::uniform_int_distribution<std::uint64_t> pick(0, size - 1);
  const std::uint32_t dim = options_.action_dim;
  for (std::uint32_t b = 0; b < batch; ++b) {
    const std::uint64_t slot = (begin_ + pick(rng_)) % options_.capacity;
    const Transition& t = transitions_[slot];
    std::memcpy(out->obs.data() + std::size_t{b} * kFrameBytes, FrameSlot(t.obs_frame), kFrameBytes);
    std::memcpy(out->next_obs.data() + std::size_t{b} * kFrameBytes, FrameSlot(t.obs_frame + 1), kFrameBytes);
    if (dim == 0) {
      out->actions[b] = t.action;
    } else {
      for (std::uint32_t d = 0; d < dim; ++d) out->continuous_actions[b * dim + d] = continuous_actions_[slot * dim + d];
    }
    out->rewards[b] = t.reward;
    out->terminals[b] = t.terminal;
  }
  out->replay_size = size;
  out->inserted_total = counters_.inserted;
  counters_.sampled += batch;
  return Status::Ok();
}

std::uint64_t ReplayTable::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return end_ - begin_;
}

ReplayTable::Counters ReplayTable::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counters_;
}

}  // namespace camrl::replay
