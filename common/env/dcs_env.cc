#include <cstring>

#include "common/env/rng.h"
#include "common/env/simulators.h"
#include "common/nn/kernels.h"

namespace camrl::env {
namespace {
int IndexOf(const int* values, int n, int v) {
  for (int i = 0; i < n; ++i) if (values[i] == v) return i;
  return -1;
}
}  // namespace

DcsEnv::DcsEnv(std::shared_ptr<const EnvData> data, const EnvOptions& options)
    : Env(std::move(data), options,
          options.episode_length > 0 ? options.episode_length : DefaultEpisodeLength(EnvKind::kDcs)) {
  Reset(0);
}

void DcsEnv::Reset(std::uint64_t episode_seed) {
  Rng rng(episode_seed);
  state_ = EnvState();
  state_.subject = rng.Uniform(0, static_cast<int>(data_->subjects.size()));
  state_.tilt = kDcsTilts[rng.Uniform(0, kDcsNumTilts)];
  state_.pan = kDcsPans[rng.Uniform(0, kDcsNumPans)];
  error_ = DcsError(state_.tilt, state_.pan);
}

StepResult DcsEnv::Step(const Action& action) {
  CAMRL_CHECK(state_.step < episode_length_);
  const float previous = error_;
  state_ = NextState(EnvKind::kDcs, state_, action);
  error_ = DcsError(state_.tilt, state_.pan);
  return {ComputeReward(options_.reward, error_, previous), error_, state_.step >= episode_length_};
}

void DcsEnv::Observe(std::uint8_t* frame, float* tensor) const {
  const int t = IndexOf(kDcsTilts, kDcsNumTilts, state_.tilt);
  const int p = IndexOf(kDcsPans, kDcsNumPans, state_.pan);
  std::memcpy(frame, data_->subjects[state_.subject].Face(t, p), kFrameBytes);
  if (tensor != nullptr) nn::kernels::Active().frame_to_tensor(frame, tensor);
}

}  // namespace camrl::env
