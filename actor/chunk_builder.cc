#include "actor/chunk_builder.h"

#include <algorithm>
#include <cstring>

#include "common/status.h"

namespace camrl::actor {

ChunkBuilder::ChunkBuilder(std::uint32_t env_index, int chunk_length, int action_dim)
    : env_index_(env_index), chunk_length_(chunk_length), action_dim_(action_dim) {
  CAMRL_CHECK(chunk_length >= 1 && action_dim >= 0);
}

void ChunkBuilder::StartChunk(const std::uint8_t* frame, std::uint32_t first_step) {
  transport::TrajectoryChunk& c = chunk_;
  c.env_index = env_index_;
  c.episode_id = episode_id_;
  c.policy_version = 0;
  c.first_step = first_step;
  c.episode_end = false;
  c.action_dim = static_cast<std::uint32_t>(action_dim_);
  c.frames.reserve(std::size_t(chunk_length_ + 1) * kFrameBytes);
  c.frames.assign(frame, frame + kFrameBytes);
  c.actions.clear();
  c.continuous_actions.clear();
  c.rewards.clear();
  c.errors.clear();
  c.terminals.clear();
}

void ChunkBuilder::BeginEpisode(std::uint64_t episode_id, const std::uint8_t* frame) {
  episode_id_ = episode_id;
  episode_step_ = 0;
  in_episode_ = true;
  StartChunk(frame, 0);
}

void ChunkBuilder::AddStep(const ChunkStep& step, const std::uint8_t* next_frame) {
  CAMRL_CHECK(in_episode_ && !ready());
  transport::TrajectoryChunk& c = chunk_;
  // The version of the oldest action: a chunk is never credited to newer weights than
  // the ones that produced all of it.
  if (c.num_steps() == 0) c.policy_version = step.policy_version;
  if (action_dim_ == 0) {
    c.actions.push_back(step.discrete_action);
  } else {
    CAMRL_CHECK(step.continuous_action != nullptr);
    c.continuous_actions.insert(c.continuous_actions.end(), step.continuous_action,
                                step.continuous_action + action_dim_);
  }
  c.rewards.push_back(step.reward);
  c.errors.push_back(step.error);
  c.terminals.push_back(step.episode_end ? 1 : 0);
  c.frames.insert(c.frames.end(), next_frame, next_frame + kFrameBytes);
  c.episode_end = step.episode_end;
  ++episode_step_;
}

bool ChunkBuilder::ready() const {
  return chunk_.num_steps() >= chunk_length_ || (chunk_.num_steps() > 0 && chunk_.episode_end);
}

void ChunkBuilder::TakeChunk(transport::TrajectoryChunk* out) {
  CAMRL_CHECK(ready());
  std::swap(*out, chunk_);
  if (out->episode_end) {
    in_episode_ = false;
    // Keep the buffers' capacity for the next episode's chunks.
    chunk_.rewards.clear();
    return;
  }
  StartChunk(out->frame(out->num_steps()), episode_step_);
}

}  // namespace camrl::actor
