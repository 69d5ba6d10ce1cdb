#include "tools/run/run_progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <utility>

#include "common/cli/progress.h"
#include "common/messages/stats_schema.h"

namespace camrl::cli {

RunProgress SummarizeStats(const std::vector<transport::RoleStats>& stats, double elapsed_s,
                           double total_updates) {
  RunProgress p;
  p.elapsed_s = elapsed_s;
  p.total_updates = total_updates;
  double actor_steps = 0, error_sum = 0;
  int error_n = 0;
  for (const transport::RoleStats& r : stats) {
    if (r.role == "learner") {
      p.have_learner = true;
      p.updates = r.Get(stats::learner::kUpdates);
      p.updates_per_s = r.Get(stats::learner::kUpdatesPerS);
      p.loss = r.Get(stats::learner::kLoss);
      if (r.Get(stats::learner::kTotalUpdates) > 0) p.total_updates = r.Get(stats::learner::kTotalUpdates);
      if (r.Get(stats::learner::kEvalUpdate, -1) >= 0) {
        p.have_eval = true;
        p.eval_update = r.Get(stats::learner::kEvalUpdate);
        p.eval_dcs = r.Get(stats::learner::kEvalTiltDeg, -1) >= 0;
        p.eval_a = p.eval_dcs ? r.Get(stats::learner::kEvalTiltDeg) : r.Get(stats::learner::kEvalPositionPx);
        p.eval_b = p.eval_dcs ? r.Get(stats::learner::kEvalPanDeg) : r.Get(stats::learner::kEvalZoomPx);
      }
      p.learner_cpu = r.Get(stats::kCpuPercent, -1);
    } else if (r.role == "replay") {
      p.have_replay = true;
      p.env_steps = r.Get(stats::replay::kTransitionsInserted);
      p.chunks_rejected = r.Get(stats::replay::kChunksRejected);
      p.replay_cpu = r.Get(stats::kCpuPercent, -1);
    } else if (r.role == "actor") {
      ++p.actors_seen;
      actor_steps += r.Get(stats::actor::kEnvSteps);
      p.actor_steps_per_s += r.Get(stats::actor::kStepsPerS);
      if (const double cpu = r.Get(stats::kCpuPercent, -1); cpu >= 0) p.actors_cpu = std::max(0.0, p.actors_cpu) + cpu;
      if (r.Get(stats::actor::kEpisodes) > 0) {
        error_sum += r.Get(stats::actor::kMeanFinalError);
        ++error_n;
      }
      if (r.id == 0 || p.epsilon < 0) {
        const double sigma = r.Get(stats::actor::kNoiseSigma, -1);
        p.continuous = sigma >= 0;
        p.epsilon = p.continuous ? sigma : r.Get(stats::actor::kEpsilon, -1);
      }
    }
  }
  if (!p.have_replay) p.env_steps = actor_steps;
  if (error_n > 0) p.episode_error = error_sum / error_n;
  if (p.updates_per_s > 0 && p.total_updates > p.updates) {
    p.eta_s = (p.total_updates - p.updates) / p.updates_per_s;
  }
  return p;
}

std::string FormatProgress(const RunProgress& p) {
  std::string line = FormatSeconds(p.elapsed_s);
  while (line.size() < 6) line = " " + line;
  char b[128];
  std::snprintf(b, sizeof(b), " | env %s (%.0f/s)", FormatCount(p.env_steps).c_str(), p.actor_steps_per_s);
  line += b;
  if (p.have_learner) {
    std::snprintf(b, sizeof(b), " | upd %s/%s %.1f/s | loss %.4g", FormatCount(p.updates).c_str(),
                  FormatCount(p.total_updates).c_str(), p.updates_per_s, p.loss);
    line += b;
  } else {
    line += " | learner starting";
  }
  if (p.epsilon >= 0) {
    std::snprintf(b, sizeof(b), " | %s %.3f", p.continuous ? "sigma" : "eps", p.epsilon);
    line += b;
  }
  if (p.episode_error >= 0) {
    std::snprintf(b, sizeof(b), " | ep err %.3f", p.episode_error);
    line += b;
  }
  if (p.have_eval) {
    std::snprintf(b, sizeof(b), " | eval@%s %.1f/%.1f %s", FormatCount(p.eval_update).c_str(), p.eval_a,
                  p.eval_b, p.eval_dcs ? "deg" : "px");
    line += b;
  }
  if (p.chunks_rejected > 0) {
    std::snprintf(b, sizeof(b), " | rejected %.0f", p.chunks_rejected);
    line += b;
  }
  std::string cpu;
  for (const auto& [letter, percent] : {std::pair<const char*, double>{"L", p.learner_cpu}, {"R", p.replay_cpu},
                                        {"A", p.actors_cpu}}) {
    if (percent < 0) continue;
    std::snprintf(b, sizeof(b), " %s %.0f%%", letter, percent);
    cpu += b;
  }
  if (!cpu.empty()) line += " | cpu" + cpu;
  line += " | ETA " + FormatSeconds(p.eta_s);
  return line;
}

ProgressLine::ProgressLine() : tty_(::isatty(STDOUT_FILENO) == 1) {}

}  // namespace camrl::cli
