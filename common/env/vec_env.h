// N copies of one simulator stepped together, writing into the caller's preallocated batch
// buffers (EnvPool style: nothing is copied or allocated on the hot path).
//
// Env i draws its episodes from its own stream seeded with (seed + i), so a VecEnv is
// deterministic for a seed given the actions. When an episode ends the env resets at once:
// the step reports done, reward and error of the last action, the state and (optionally)
// the frame the episode ended in, and the observation written is the new episode's first.
//
// Thread safety: not thread-safe; one VecEnv per thread.
#ifndef CAMRL_COMMON_ENV_VEC_ENV_H_
#define CAMRL_COMMON_ENV_VEC_ENV_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "common/env/env.h"
#include "common/status.h"

namespace camrl::env {

// Where a batch of observations goes; entry i of each array belongs to env i.
struct ObservationBatch {
  std::uint8_t* frames = nullptr;  // required: n * kFrameBytes
  float* tensors = nullptr;        // optional: n * kFrameBytes mean-subtracted floats
  EnvState* states = nullptr;      // optional: n states (of the observation written)
};

// What a batch step reports besides the observations; all optional except `results`.
struct StepBatch {
  StepResult* results = nullptr;        // required: n
  EnvState* final_states = nullptr;     // optional: n; state after the action (pre-reset)
  std::uint8_t* final_frames = nullptr; // optional: n * kFrameBytes; written only where done
};

class VecEnv {
 public:
  // InvalidArgument when num_envs < 1 or the options are bad.
  static StatusOr<std::unique_ptr<VecEnv>> Create(EnvKind kind,
                                                  std::shared_ptr<const EnvData> data,
                                                  const EnvOptions& options, int num_envs,
                                                  std::uint64_t seed);

  int size() const { return static_cast<int>(envs_.size()); }
  EnvKind kind() const { return kind_; }
  const Env& env(int i) const { return *envs_[i]; }

  // Starts a new episode in every env and writes the observations.
  void Reset(const ObservationBatch& out);
  // `actions` has size() entries. Steps every env, auto-resetting those that finish.
  void Step(const Action* actions, const ObservationBatch& out, const StepBatch& step);

 private:
  VecEnv() = default;
  void ResetOne(int i);

  EnvKind kind_ = EnvKind::kDcs;
  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<std::uint64_t> streams_;  // per-env episode-seed generator state
};

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_VEC_ENV_H_
