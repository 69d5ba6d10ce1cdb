#include "common/env/evaluate.h"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "common/env/rng.h"

namespace camrl::env {

std::uint64_t EvalEpisodeSeed(std::uint64_t seed, int episode) {
  std::uint64_t s = seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(episode);
  SplitMix64(&s);
  return SplitMix64(&s);
}

StatusOr<EvalResult> Evaluate(EnvKind kind, std::shared_ptr<const EnvData> data, Agent& agent,
                              const EvalOptions& options) {
  if (options.episodes < 1) return InvalidArgumentError("eval episodes must be >= 1");
  if (options.batch < 1) return InvalidArgumentError("eval batch must be >= 1");
  const int batch = std::min(options.batch, options.episodes);
  std::vector<std::unique_ptr<Env>> envs;
  for (int i = 0; i < batch; ++i) {
    CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<Env> env, MakeEnv(kind, data, options.env));
    envs.push_back(std::move(env));
  }
  const int length = envs[0]->episode_length();
  std::vector<std::uint8_t> frames(batch * kFrameBytes);
  std::vector<float> tensors(batch * kFrameBytes);
  std::vector<EnvState> states(batch);
  std::vector<Action> actions(batch);

  EvalResult result;
  result.kind = kind;
  result.episodes = options.episodes;
  double sum_error = 0, sum_reward = 0, sum_final_error = 0;
  for (int start = 0; start < options.episodes; start += batch) {
    const int n = std::min(batch, options.episodes - start);
    for (int i = 0; i < n; ++i) {
      envs[i]->Reset(EvalEpisodeSeed(options.seed, start + i));
      result.initial_states.push_back(envs[i]->state());
    }
    for (int t = 0; t < length; ++t) {
      for (int i = 0; i < n; ++i) {
        envs[i]->Observe(&frames[i * kFrameBytes], &tensors[i * kFrameBytes]);
        states[i] = envs[i]->state();
      }
      AgentInput input{kind, n, tensors.data(), frames.data(), states.data()};
      Status st = agent.Act(input, actions.data());
      if (!st.ok()) return st.WithContext("agent " + agent.name());
      for (int i = 0; i < n; ++i) {
        StepResult r = envs[i]->Step(actions[i]);
        sum_error += r.error;
        sum_reward += r.reward;
      }
      if (options.on_progress) options.on_progress(start + n * double(t + 1) / length, options.episodes);
    }
    for (int i = 0; i < n; ++i) {
      const EnvState& s = envs[i]->state();
      result.final_states.push_back(s);
      sum_final_error += envs[i]->error();
      result.tilt_error_deg += std::abs(s.tilt);
      result.pan_error_deg += std::abs(s.pan);
      result.position_error_px += std::abs(s.cx - s.fx) + std::abs(s.cy - s.fy);
      result.zoom_error_px += std::abs(s.z - kCcsTargetZoom);
    }
  }
  const double e = options.episodes;
  result.tilt_error_deg /= e;
  result.pan_error_deg /= e;
  result.position_error_px /= e;
  result.zoom_error_px /= e;
  result.mean_error = sum_error / (e * length);
  result.mean_final_error = sum_final_error / e;
  result.mean_episode_reward = sum_reward / e;
  return result;
}

std::string EvalResultJson(const EvalResult& r, const std::string& split, const std::string& agent) {
  nlohmann::ordered_json j;
  j["env"] = EnvKindName(r.kind);
  j["split"] = split;
  j["episodes"] = r.episodes;
  j["agent"] = agent;
  if (r.kind == EnvKind::kDcs) {
    j["tilt_error_deg"] = r.tilt_error_deg;
    j["pan_error_deg"] = r.pan_error_deg;
  } else {
    j["position_error_px"] = r.position_error_px;
    j["zoom_error_px"] = r.zoom_error_px;
  }
  j["mean_error"] = r.mean_error;
  j["mean_final_error"] = r.mean_final_error;
  j["mean_episode_reward"] = r.mean_episode_reward;
  return j.dump();
}

std::string EvalResultTable(const EvalResult& r, const std::string& split, const std::string& agent) {
  char buf[512];
  std::string out;
  std::snprintf(buf, sizeof buf, "env %s  agent %s  split %s  episodes %d\n", EnvKindName(r.kind),
                agent.c_str(), split.c_str(), r.episodes);
  out += buf;
  if (r.kind == EnvKind::kDcs) {
    std::snprintf(buf, sizeof buf, "  tilt error (deg)     %8.2f\n  pan error (deg)      %8.2f\n",
                  r.tilt_error_deg, r.pan_error_deg);
  } else {
    std::snprintf(buf, sizeof buf, "  position error (px)  %8.2f\n  zoom error (px)      %8.2f\n",
                  r.position_error_px, r.zoom_error_px);
  }
  out += buf;
  std::snprintf(buf, sizeof buf,
                "  mean step error      %8.4f\n  mean final error     %8.4f\n"
                "  mean episode reward  %8.3f\n",
                r.mean_error, r.mean_final_error, r.mean_episode_reward);
  out += buf;
  return out;
}

}  // namespace camrl::env
