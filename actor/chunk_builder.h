// Cuts the experience of one environment copy into TrajectoryChunks (messages.h): at most
// K consecutive steps of one episode, K + 1 frames, each frame of the chunk stored once.
//
// Terminal flags: an episode here ends only by its time limit (50 DCS / 100 CCS steps,
// never early). The paper's authors trained with keras-rl, whose fit() forces done = True
// at nb_max_episode_steps and stores that transition with terminal = True, so its TD
// target is the reward alone. We follow them: the last transition of an episode carries
// terminal = 1 (and episode_end), every other one terminal = 0.
//
// Not thread-safe; one builder per environment copy.
#ifndef CAMRL_ACTOR_CHUNK_BUILDER_H_
#define CAMRL_ACTOR_CHUNK_BUILDER_H_

#include <cstdint>

#include "common/messages/messages.h"

namespace camrl::actor {

struct ChunkStep {
  int discrete_action = 0;                 // discrete kinds
  const float* continuous_action = nullptr;// action_dim floats when continuous
  float reward = 0;
  float error = 0;
  bool episode_end = false;                // this step ends the episode (time limit)
  std::uint64_t policy_version = 0;        // weights version that chose the action
};

class ChunkBuilder {
 public:
  // chunk_length K >= 1; action_dim 0 = discrete.
  ChunkBuilder(std::uint32_t env_index, int chunk_length, int action_dim);

  // Starts a new episode whose first observation is `frame` (kFrameBytes). Any unfinished
  // chunk is discarded (it cannot happen in normal use: episodes end with a full chunk).
  void BeginEpisode(std::uint64_t episode_id, const std::uint8_t* frame);

  // Records one transition to `next_frame`. REQUIRES: BeginEpisode was called and the
  // ready chunk (if any) was taken.
  void AddStep(const ChunkStep& step, const std::uint8_t* next_frame);

  // True when the chunk has K steps or its last step ended the episode.
  bool ready() const;
  int steps() const { return chunk_.num_steps(); }

  // Moves the ready chunk into *out (whose buffers are reused). If the episode goes on,
  // the next chunk starts at the ready chunk's last frame; otherwise BeginEpisode must be
  // called next. REQUIRES: ready().
  void TakeChunk(transport::TrajectoryChunk* out);

 private:
  void StartChunk(const std::uint8_t* frame, std::uint32_t first_step);

  std::uint32_t env_index_;
  int chunk_length_;
  int action_dim_;
  bool in_episode_ = false;
  std::uint64_t episode_id_ = 0;
  std::uint32_t episode_step_ = 0;  // steps taken in the episode so far
  transport::TrajectoryChunk chunk_;
};

}  // namespace camrl::actor

#endif  // CAMRL_ACTOR_CHUNK_BUILDER_H_
