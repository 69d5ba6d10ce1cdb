#include "common/env/vec_env.h"

#include <cstring>

#include "common/env/rng.h"

namespace camrl::env {

StatusOr<std::unique_ptr<VecEnv>> VecEnv::Create(EnvKind kind, std::shared_ptr<const EnvData> data,
                                                 const EnvOptions& options, int num_envs,
                                                 std::uint64_t seed) {
  if (num_envs < 1) return InvalidArgumentError("VecEnv needs at least 1 env, got " + std::to_string(num_envs));
  std::unique_ptr<VecEnv> vec(new VecEnv());
  vec->kind_ = kind;
  for (int i = 0; i < num_envs; ++i) {
    CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<Env> env, MakeEnv(kind, data, options));
    vec->envs_.push_back(std::move(env));
    std::uint64_t s = seed + static_cast<std::uint64_t>(i);
    vec->streams_.push_back(SplitMix64(&s));  // decorrelates neighbouring seeds
  }
  return vec;
}

void VecEnv::ResetOne(int i) { envs_[i]->Reset(SplitMix64(&streams_[i])); }

void VecEnv::Reset(const ObservationBatch& out) {
  CAMRL_CHECK(out.frames != nullptr);
  for (int i = 0; i < size(); ++i) {
    ResetOne(i);
    envs_[i]->Observe(out.frames + i * kFrameBytes, out.tensors ? out.tensors + i * kFrameBytes : nullptr);
    if (out.states) out.states[i] = envs_[i]->state();
  }
}

void VecEnv::Step(const Action* actions, const ObservationBatch& out, const StepBatch& step) {
  CAMRL_CHECK(out.frames != nullptr && step.results != nullptr);
  for (int i = 0; i < size(); ++i) {
    Env& env = *envs_[i];
    StepResult r = env.Step(actions[i]);
    step.results[i] = r;
    if (step.final_states) step.final_states[i] = env.state();
    std::uint8_t* frame = out.frames + i * kFrameBytes;
    float* tensor = out.tensors ? out.tensors + i * kFrameBytes : nullptr;
    if (r.done) {
      if (step.final_frames) env.Observe(step.final_frames + i * kFrameBytes, nullptr);
      ResetOne(i);
    }
    env.Observe(frame, tensor);
    if (out.states) out.states[i] = env.state();
  }
}

}  // namespace camrl::env
