// One greedy episode of an agent, step by step, as the pictures need it: the observation the
// agent saw before each action, the true state, the error, and the action it chose.
//
// The initial state of episode k is the one the evaluation protocol uses for the same seed
// (Env::Reset(EvalEpisodeSeed(seed, k))), so a picture shows exactly an episode that
// `camrl eval --seed S` scored.
#ifndef CAMRL_TOOLS_RENDER_EPISODE_RECORD_H_
#define CAMRL_TOOLS_RENDER_EPISODE_RECORD_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/env/agent.h"
#include "common/env/env.h"
#include "common/frame.h"
#include "common/status.h"

namespace camrl::render {

struct EpisodeStep {
  std::array<std::uint8_t, kFrameBytes> observation{};  // what the agent saw at this state
  env::EnvState state;
  float error = 0;         // e of `state`
  bool has_action = false; // false for the state after the last action
  env::Action action;      // what the agent did from `state`
};

struct EpisodeRecord {
  env::EnvKind kind = env::EnvKind::kDcs;
  int episode = 0;                // k of the evaluation protocol
  int person = 0, series = 0;     // of the subject
  std::vector<EpisodeStep> steps; // episode_length + 1 entries (initial .. final state)
  // CCS only: the 512x512x3 BGR frame the window moves over (fixed for the episode).
  std::vector<std::uint8_t> ccs_frame;
};

// Runs episode `episode` of the protocol with `seed` on `env` (greedy: whatever `agent`
// returns); `data` is the env's data (for the subject's person and series). The agent's
// status is returned if it fails.
StatusOr<EpisodeRecord> RecordEpisode(env::Env& env, const env::EnvData& data, env::Agent& agent,
                                      std::uint64_t seed, int episode);

// "stay", "tilt-", "pan+", "right", "zoom in", "(+12,-3,+0)px" (continuous, in pixels).
std::string ActionLabel(env::EnvKind kind, const env::Action& action);

// One line per state, all numbers: "t,action,a0,a1,a2,tilt,pan,cx,cy,z,fx,fy,error", where
// action is the discrete action taken from the state (-1 for the final state and for
// ccs-cont, whose action is a0..a2); cx..fy are 0 for DCS. The numbers behind the pictures.
Status WriteEpisodeCsv(const EpisodeRecord& record, const std::string& path);

}  // namespace camrl::render

#endif  // CAMRL_TOOLS_RENDER_EPISODE_RECORD_H_
