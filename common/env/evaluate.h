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

// The figures of a subset of an evaluation's episodes: one person's, or one initial-pose
// region's (InitialPoseRegion).
struct EvalGroup {
  std::string key;  // "01" (person), "tilt<=15 pan<=45" (region)
  int episodes = 0;
  double tilt_error_deg = 0, pan_error_deg = 0;        // DCS, as in EvalResult
  double position_error_px = 0, zoom_error_px = 0;     // CCS
  double mean_final_error = 0;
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
  // The same figures per person of the split (ascending, persons without an episode left
  // out) and per initial-pose region (the four of InitialPoseRegion, in that order, empty
  // ones left out), so that one sees whom and from where an agent fails.
  std::vector<EvalGroup> per_person;
  std::vector<EvalGroup> per_region;
};

// The region of an initial pose, by |tilt| and |pan| bands: "tilt<=15 pan<=45",
// "tilt<=15 pan>45", "tilt>15 pan<=45", "tilt>15 pan>45" on DCS; on CCS (whose poses are
// the 5 x 7 of tilt -30..30 and pan -45..45) the pan band is 15 instead of 45. The bands cut
// each simulator's initial-pose grid about in half: near frontal (DCS: |tilt| within one
// grid step of 0, |pan| within three; CCS: within one step of both) against the rest.
std::string InitialPoseRegion(EnvKind kind, int tilt, int pan);

// The episode seed of episode k (what Env::Reset receives).
std::uint64_t EvalEpisodeSeed(std::uint64_t seed, int episode);

// InvalidArgument for bad options; the agent's status if it fails.
StatusOr<EvalResult> Evaluate(EnvKind kind, std::shared_ptr<const EnvData> data, Agent& agent,
                              const EvalOptions& options = {});

// One JSON object on one line: {"env":..., "split":..., "episodes":..., "agent":...,
// then "tilt_error_deg"/"pan_error_deg" (DCS) or "position_error_px"/"zoom_error_px" (CCS),
// "mean_error", "mean_final_error", "mean_episode_reward", then "per_person" and
// "per_region": objects keyed by EvalGroup::key, each {"episodes", the two error keys,
// "mean_final_error"}}.
std::string EvalResultJson(const EvalResult& result, const std::string& split,
                           const std::string& agent);
// The "per_person" or "per_region" object of EvalResultJson, as JSON text.
std::string EvalGroupsJson(EnvKind kind, const std::vector<EvalGroup>& groups);
// A small human-readable table of the same figures, per person and per region below.
std::string EvalResultTable(const EvalResult& result, const std::string& split,
                            const std::string& agent);

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_EVALUATE_H_
