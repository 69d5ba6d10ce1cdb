// The paper's evaluation protocol: a fixed set of initial states (a
// function of the seed and the episode number only, so every agent meets the same ones),
// a greedy agent, the state after the last step as the result.
//
// Episodes run in lockstep batches: the agent is called with up to `batch` observations at
// a time, which is how a network agent wants them.
#ifndef CAMRL_COMMON_ENV_EVALUATE_H_
#define CAMRL_COMMON_ENV_EVALUATE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/env/agent.h"
#include "common/env/env.h"
#include "common/status.h"

namespace camrl::env {

constexpr std::uint64_t kDefaultEvalSeed = 20190335;

struct EvalOptions {
  int episodes = 500;                      // the paper's count
  std::uint64_t seed = kDefaultEvalSeed;   // fixes the initial states
  int batch = 100;                         // episodes stepped together (agent batch size)
  EnvOptions env;                          // reward options (affect only mean_reward)
  // Called after every batch step with the episodes done so far (fractional: episodes of
  // the current batch count by their steps taken) and `episodes`. May be empty.
  std::function<void(double done, int total)> on_progress;
};

struct EvalResult {
  EnvKind kind = EnvKind::kDcs;
  int episodes = 0;
  // DCS: mean |final tilt| and |final pan|, degrees.
  double tilt_error_deg = 0, pan_error_deg = 0;
  // CCS: mean final |cx - fx| + |cy - fy| and |z - 96|, pixels.
  double position_error_px = 0, zoom_error_px = 0;
  double mean_error = 0;           // e averaged over every step of every episode
  double mean_final_error = 0;     // e after the last step
  double mean_episode_reward = 0;  // sum of rewards per episode, averaged
  std::vector<EnvState> initial_states;  // per episode
  std::vector<EnvState> final_states;    // per episode
};

// The episode seed of episode k (what Env::Reset receives).
std::uint64_t EvalEpisodeSeed(std::uint64_t seed, int episode);

// InvalidArgument for bad options; the agent's status if it fails.
StatusOr<EvalResult> Evaluate(EnvKind kind, std::shared_ptr<const EnvData> data, Agent& agent,
                              const EvalOptions& options = {});

// One JSON object on one line: {"env":..., "split":..., "episodes":..., "agent":...,
// then "tilt_error_deg"/"pan_error_deg" (DCS) or "position_error_px"/"zoom_error_px" (CCS),
// "mean_error", "mean_final_error", "mean_episode_reward"}.
std::string EvalResultJson(const EvalResult& result, const std::string& split,
                           const std::string& agent);
// A small human-readable table of the same figures.
std::string EvalResultTable(const EvalResult& result, const std::string& split,
                            const std::string& agent);

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_EVALUATE_H_
