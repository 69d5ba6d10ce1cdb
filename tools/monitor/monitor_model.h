// What `camrl monitor` shows, computed from the stats topic (stats_channel.h: the newest
// RoleStats of every replay, learner and actor) and the replay's flow state
// (flow_channel.h). DDS-free and clock-free: the command feeds observations with its own
// time, tests feed made-up ones.
//
// Figures and where they come from (names are the publishers' stats keys):
//   actor   steps_per_s, env_steps, episodes, mean_final_error, mean_episode_reward,
//           epsilon | noise_sigma, weights_version (lag = learner's weights_version minus
//           it), flow_blocked_s, write_timeouts, final
//   replay  size, capacity, transitions_inserted (insert rate: from successive
//           observations), transitions_sampled, insert_waits / insert_blocked_s and
//           sample_waits / sample_blocked_s (the rate limiter), chunks_staged,
//           staging_capacity, flow_accepting, chunks_rejected
//   learner updates, total_updates, updates_per_s, loss, mean_q, weights_version,
//           eval_update + eval_tilt_deg/eval_pan_deg | eval_position_px/eval_zoom_px +
//           eval_final_error, best_score, best_update
//   every   cpu_percent: the process's CPU use over its last stats interval, in percent of
//           one core (so 180 = nearly two cores), -1 unknown (a publisher that predates it)
// A publisher whose stats stop changing for `stale_after_s` is shown as stale (crashed,
// stopped, or cut off); its last figures stay visible.
#ifndef CAMRL_TOOLS_MONITOR_MONITOR_MODEL_H_
#define CAMRL_TOOLS_MONITOR_MONITOR_MODEL_H_

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/messages/messages.h"

namespace camrl::monitor {

struct ActorView {
  std::uint32_t id = 0;
  double env_steps = 0, steps_per_s = 0, episodes = 0;
  double episode_error = -1;   // mean final error of the last 100 episodes; -1 before one
  double episode_reward = 0;
  double exploration = -1;     // epsilon, or noise sigma when `continuous`; -1 unknown
  bool continuous = false;
  double weights_version = 0;
  double version_lag = -1;     // learner's version - this actor's (>= 0); -1 without a learner
  double flow_blocked_s = 0, write_timeouts = 0;
  double cpu_percent = -1;     // -1 unknown
  bool final = false;          // published its last stats (stopped cleanly)
  double age_s = 0;            // since its stats last changed
  bool stale = false;
};

struct ReplayView {
  bool present = false;
  double size = 0, capacity = 0, inserted = 0, sampled = 0;
  double insert_rate = -1;     // transitions/s between the last two observations; -1 unknown
  double insert_waits = 0, insert_blocked_s = 0, sample_waits = 0, sample_blocked_s = 0;
  double staged = 0, staging_capacity = 0;
  bool accepting = true;
  double chunks_rejected = 0;
  double cpu_percent = -1;
  double age_s = 0;
  bool stale = false;
};

struct LearnerView {
  bool present = false;
  double updates = 0, total_updates = 0, updates_per_s = 0, loss = 0, mean_q = 0;
  double weights_version = 0;
  double eta_s = -1;
  bool has_eval = false, eval_dcs = true;
  double eval_update = 0, eval_a = 0, eval_b = 0, eval_final_error = 0;
  double best_score = -1, best_update = -1;
  double cpu_percent = -1;
  double age_s = 0;
  bool stale = false;
};

struct MonitorSnapshot {
  std::string experiment;
  std::uint32_t domain = 0;
  double elapsed_s = 0;        // since the monitor started
  LearnerView learner;
  ReplayView replay;
  std::vector<ActorView> actors;  // by id
  bool stop_requested = false;
  std::string stop_reason;

  bool anything_heard() const { return learner.present || replay.present || !actors.empty(); }
  // Every role is there: replay, learner and at least one actor.
  bool complete() const { return learner.present && replay.present && !actors.empty(); }
  // Every publisher seen has gone stale or said final, or a stop was requested.
  bool experiment_over() const;
  // Roles not heard from ("replay", "learner", "actors").
  std::vector<std::string> missing() const;
};

class MonitorModel {
 public:
  MonitorModel(std::string experiment, std::uint32_t domain, double stale_after_s = 5.0);

  // Feeds the newest stats of every publisher, as seen at `now_s` (monitor clock).
  void Observe(const std::vector<transport::RoleStats>& stats, double now_s);
  void SetStop(bool requested, const std::string& reason);
  // The replay's flow state (flow_channel.h), fresher (~100 ms) than its stats.
  void SetFlow(bool accepting, double staged, double staging_capacity);

  MonitorSnapshot Snapshot(double now_s) const;

 private:
  struct Seen {
    transport::RoleStats stats;
    double changed_s = 0;          // monitor time its time_ns last changed
    // Replay only: (publisher seconds, transitions_inserted) of the last ~5 s.
    std::vector<std::pair<double, double>> history;
    double insert_rate = -1;
  };
  std::string experiment_;
  std::uint32_t domain_;
  double stale_after_s_;
  double start_s_ = -1;
  std::map<std::pair<std::string, std::uint32_t>, Seen> seen_;
  bool have_flow_ = false, flow_accepting_ = true;
  double flow_staged_ = 0, flow_capacity_ = 0;
  bool stop_requested_ = false;
  std::string stop_reason_;
};

// The terminal block: a header, the learner, the replay and one row per actor. Lines end
// with '\n'; no escape codes (the caller adds cursor movement on a TTY).
std::string FormatText(const MonitorSnapshot& s);

// One line of JSON (no trailing newline), every figure above by name.
std::string FormatJson(const MonitorSnapshot& s);

}  // namespace camrl::monitor

#endif  // CAMRL_TOOLS_MONITOR_MONITOR_MODEL_H_
