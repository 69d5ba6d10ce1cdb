// The three simulators of the paper behind one interface:
//   dcs       Drone Control Simulator: 5 discrete actions, 50-step episodes, state (tilt, pan)
//   ccs       Camera Control Simulator, 7 discrete actions, 100-step episodes
//   ccs-cont  the same camera with a continuous action in [-1, 1]^3
// An environment is deterministic: Reset(episode_seed) fixes the whole episode given the
// actions (the transitions have no randomness). Observations are written into buffers the
// caller owns, so nothing is allocated while stepping.
//
// Thread safety: an Env is not thread-safe; distinct Envs sharing one EnvData are.
#ifndef CAMRL_COMMON_ENV_ENV_H_
#define CAMRL_COMMON_ENV_ENV_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "common/env/ccs_scenery.h"
#include "common/env/env_data.h"
#include "common/env/reward.h"
#include "common/status.h"

namespace camrl::env {

enum class EnvKind { kDcs, kCcs, kCcsCont };

// "dcs" | "ccs" | "ccs-cont".
StatusOr<EnvKind> ParseEnvKind(const std::string& name);
const char* EnvKindName(EnvKind kind);
bool IsContinuous(EnvKind kind);
// 5 for DCS, 7 for CCS, 0 for CCS continuous.
int NumDiscreteActions(EnvKind kind);
// 3 for CCS continuous, 0 otherwise.
int ContinuousActionDims(EnvKind kind);
// 50 for DCS, 100 for CCS.
int DefaultEpisodeLength(EnvKind kind);

// DCS discrete actions.
enum DcsAction : int { kDcsStay = 0, kDcsTiltDown = 1, kDcsTiltUp = 2, kDcsPanDown = 3, kDcsPanUp = 4 };
// CCS discrete actions ("In" = z - 10, a closer crop; "Out" = z + 10).
enum CcsAction : int {
  kCcsStay = 0, kCcsDown = 1 /* cy += 5 */, kCcsUp = 2 /* cy -= 5 */,
  kCcsRight = 3 /* cx += 5 */, kCcsLeft = 4 /* cx -= 5 */, kCcsZoomIn = 5, kCcsZoomOut = 6
};

// One action for any kind: discrete kinds read `discrete` (0 <= discrete < NumDiscreteActions;
// anything else is a programming error), ccs-cont reads `continuous` (clamped to [-1, 1], or
// to +-kMaxUnclippedAction for an env whose EnvOptions::max_continuous_action says so).
struct Action {
  int discrete = 0;
  std::array<float, 3> continuous{};

  static Action Discrete(int a) { Action r; r.discrete = a; return r; }
  static Action Continuous(float a0, float a1, float a2) {
    Action r; r.continuous = {a0, a1, a2}; return r;
  }
};

// The true state of an environment (what the oracle and the metrics see).
struct EnvState {
  int subject = 0;  // index into EnvData::subjects
  int step = 0;     // actions taken in this episode, 0 after Reset
  // DCS: the drone's pose; CCS: the (fixed) pose of the face image. Degrees.
  int tilt = 0, pan = 0;
  // CCS only: window centre and half-size in 512x512 frame pixels, the face centre, and the
  // offset at which the 256x256 image was pasted.
  int cx = 0, cy = 0, z = 0;
  float fx = 0, fy = 0;
  int offset_x = 0, offset_y = 0;
};

struct StepResult {
  float reward = 0;  // by the RewardOptions, from the error before and after the action
  float error = 0;   // e_t after the action, in [0, 1]
  bool done = false; // the episode has reached its length
};

// The paper's error of a state in DCS and CCS.
float DcsError(int tilt, int pan);
float CcsError(int cx, int cy, int z, float fx, float fy);
constexpr int kCcsFrameSide = 512;
constexpr int kCcsTargetZoom = 96;
constexpr int kCcsMinZoom = 64, kCcsMaxZoom = 192, kCcsMargin = 20;

// The bound of a continuous action when the noisy action is not clipped to the policy's
// range (actor.clip_noisy_action false, keras-rl's DDPG): ten times the paper's starting
// noise sigma (0.1) beyond the tanh range, so a Gaussian draw essentially never reaches it
// and a corrupt value still cannot move the camera far.
inline constexpr float kMaxUnclippedAction = 2.f;
// The continuous-action bound that actor.clip_noisy_action gives the actor, its envs and the
// replay's validation (one function, so the replay accepts exactly what the actor may send).
inline constexpr float NoisyActionBound(bool clip_noisy_action) {
  return clip_noisy_action ? 1.f : kMaxUnclippedAction;
}

// The state an action leads to, without stepping (what the oracle searches over). A
// continuous component is clamped to [-max_action, max_action] (NaN counts as 0).
// `round_to_nearest`: see EnvOptions.
EnvState NextState(EnvKind kind, const EnvState& state, const Action& action,
                   float max_action = 1.f, bool round_to_nearest = false);
// The error of a state for the kind.
float StateError(EnvKind kind, const EnvState& state);

struct EnvOptions {
  RewardOptions reward;    // the paper's hint reward by default
  int episode_length = 0;  // 0: the kind's default (50 DCS, 100 CCS)
  // ccs-cont: the bound a continuous action component is clamped to, 1 (the policy's tanh
  // range) or kMaxUnclippedAction (keras-rl's unclipped noisy action); anything else is a
  // programming error.
  float max_continuous_action = 1.f;
  // ccs-cont: round c + 20 * a to the nearest pixel instead of truncating it as the authors'
  // int() does (config env.continuous_rounding "nearest"; a diagnostic, off by default).
  bool round_to_nearest = false;
  // ccs, ccs-cont: domain randomisation of the frames (ccs_scenery.h); all off by default.
  SceneryOptions scenery;
};

class Env {
 public:
  virtual ~Env() = default;

  virtual EnvKind kind() const = 0;
  int episode_length() const { return episode_length_; }

  // Starts an episode; the initial state is a function of `episode_seed` alone (DCS:
  // subject, tilt, pan uniform; CCS: subject, pose, paste offset, z, cx, cy, as the paper's CCS).
  virtual void Reset(std::uint64_t episode_seed) = 0;
  // Applies the action and returns the reward and error. After `done` the next call must be
  // Reset (stepping a finished episode is a programming error).
  virtual StepResult Step(const Action& action) = 0;
  // Writes the current observation: the 64x64x3 uint8 BGR frame (kFrameBytes) and, when
  // `tensor` is not null, the same frame as floats minus the channel mean (kFrameBytes
  // floats, exactly FrameToTensor of `frame`).
  virtual void Observe(std::uint8_t* frame, float* tensor) const = 0;

  const EnvState& state() const { return state_; }
  float error() const { return error_; }

 protected:
  Env(std::shared_ptr<const EnvData> data, const EnvOptions& options, int episode_length)
      : data_(std::move(data)), options_(options), episode_length_(episode_length) {}

  std::shared_ptr<const EnvData> data_;
  EnvOptions options_;
  int episode_length_;
  EnvState state_;
  float error_ = 0;
};

// InvalidArgument for bad options; FailedPrecondition when `data` lacks what `kind` needs.
StatusOr<std::unique_ptr<Env>> MakeEnv(EnvKind kind, std::shared_ptr<const EnvData> data,
                                       const EnvOptions& options = {});

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_ENV_H_
