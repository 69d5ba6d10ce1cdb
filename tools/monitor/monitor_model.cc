#include "tools/monitor/monitor_model.h"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "common/cli/progress.h"
#include "common/messages/stats_schema.h"

namespace camrl::monitor {
namespace {

// Seconds of replay history the insert rate is averaged over.
constexpr double kRateWindowS = 5.0;

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), format, a, b, c);
  return buf;
}

// "  cpu 180%", or nothing when the publisher did not say.
std::string Cpu(double percent) { return percent >= 0 ? Fmt("  cpu %.0f%%", percent) : std::string(); }

std::string Age(bool stale, double age_s) {
  return stale ? "  [STALE: silent for " + cli::FormatSeconds(age_s) + "]" : "";
}

}  // namespace

bool MonitorSnapshot::experiment_over() const {
  if (stop_requested) return true;
  if (!anything_heard()) return false;
  if (learner.present && !learner.stale) return false;
  if (replay.present && !replay.stale) return false;
  for (const ActorView& a : actors) {
    if (!a.stale && !a.final) return false;
  }
  return true;
}

std::vector<std::string> MonitorSnapshot::missing() const {
  std::vector<std::string> m;
  if (!replay.present) m.push_back("replay");
  if (!learner.present) m.push_back("learner");
  if (actors.empty()) m.push_back("actors");
  return m;
}

MonitorModel::MonitorModel(std::string experiment, std::uint32_t domain, double stale_after_s)
    : experiment_(std::move(experiment)), domain_(domain), stale_after_s_(stale_after_s) {}

void MonitorModel::Observe(const std::vector<transport::RoleStats>& stats, double now_s) {
  if (start_s_ < 0) start_s_ = now_s;
  for (const transport::RoleStats& r : stats) {
    auto [it, fresh] = seen_.try_emplace({r.role, r.id});
    Seen& s = it->second;
    if (!fresh && s.stats.time_ns == r.time_ns) continue;
    s.stats = r;
    s.changed_s = now_s;
    if (r.role != "replay") continue;
    // Rate over the publisher's own clock, so it is right across hosts too.
    const double t = r.time_ns * 1e-9, inserted = r.Get(stats::replay::kTransitionsInserted);
    if (!s.history.empty() && (inserted < s.history.back().second || t <= s.history.back().first)) {
      s.history.clear();  // the replay restarted
    }
    s.history.emplace_back(t, inserted);
    while (s.history.size() > 2 && t - s.history[1].first >= kRateWindowS) s.history.erase(s.history.begin());
    const auto& first = s.history.front();
    s.insert_rate = s.history.size() >= 2 ? (inserted - first.second) / (t - first.first) : -1;
  }
}

void MonitorModel::SetStop(bool requested, const std::string& reason) {
  stop_requested_ = requested;
  stop_reason_ = reason;
}

void MonitorModel::SetFlow(bool accepting, double staged, double staging_capacity) {
  have_flow_ = true;
  flow_accepting_ = accepting;
  flow_staged_ = staged;
  flow_capacity_ = staging_capacity;
}

MonitorSnapshot MonitorModel::Snapshot(double now_s) const {
  MonitorSnapshot out;
  out.experiment = experiment_;
  out.domain = domain_;
  out.elapsed_s = start_s_ < 0 ? 0 : now_s - start_s_;
  out.stop_requested = stop_requested_;
  out.stop_reason = stop_reason_;
  for (const auto& [key, s] : seen_) {
    const transport::RoleStats& r = s.stats;
    const double age = now_s - s.changed_s;
    const bool stale = age > stale_after_s_;
    if (r.role == "learner") {
      LearnerView& l = out.learner;
      l.present = true;
      l.age_s = age;
      l.stale = stale;
      l.updates = r.Get(stats::learner::kUpdates);
      l.total_updates = r.Get(stats::learner::kTotalUpdates);
      l.updates_per_s = r.Get(stats::learner::kUpdatesPerS);
      l.loss = r.Get(stats::learner::kLoss);
      l.mean_q = r.Get(stats::learner::kMeanQ);
      l.weights_version = r.Get(stats::learner::kWeightsVersion);
      if (l.updates_per_s > 0 && l.total_updates > l.updates) {
        l.eta_s = (l.total_updates - l.updates) / l.updates_per_s;
      }
      if (r.Get(stats::learner::kEvalUpdate, -1) >= 0) {
        l.has_eval = true;
        l.eval_update = r.Get(stats::learner::kEvalUpdate);
        l.eval_dcs = r.Get(stats::learner::kEvalTiltDeg, -1) >= 0;
        l.eval_a = l.eval_dcs ? r.Get(stats::learner::kEvalTiltDeg) : r.Get(stats::learner::kEvalPositionPx);
        l.eval_b = l.eval_dcs ? r.Get(stats::learner::kEvalPanDeg) : r.Get(stats::learner::kEvalZoomPx);
        l.eval_final_error = r.Get(stats::learner::kEvalFinalError);
      }
      l.best_score = r.Get(stats::learner::kBestScore, -1);
      l.best_update = r.Get(stats::learner::kBestUpdate, -1);
      l.cpu_percent = r.Get(stats::kCpuPercent, -1);
    } else if (r.role == "replay") {
      ReplayView& p = out.replay;
      p.present = true;
      p.age_s = age;
      p.stale = stale;
      p.size = r.Get(stats::replay::kSize);
      p.capacity = r.Get(stats::replay::kCapacity);
      p.inserted = r.Get(stats::replay::kTransitionsInserted);
      p.sampled = r.Get(stats::replay::kTransitionsSampled);
      p.insert_rate = s.insert_rate;
      p.insert_waits = r.Get(stats::replay::kInsertWaits);
      p.insert_blocked_s = r.Get(stats::replay::kInsertBlockedS);
      p.sample_waits = r.Get(stats::replay::kSampleWaits);
      p.sample_blocked_s = r.Get(stats::replay::kSampleBlockedS);
      p.staged = r.Get(stats::replay::kChunksStaged);
      p.staging_capacity = r.Get(stats::replay::kStagingCapacity);
      p.accepting = r.Get(stats::replay::kFlowAccepting, 1) > 0.5;
      p.chunks_rejected = r.Get(stats::replay::kChunksRejected);
      p.cpu_percent = r.Get(stats::kCpuPercent, -1);
      if (have_flow_ && !stale) {  // a dead replay's last flow state says nothing
        p.accepting = flow_accepting_;
        p.staged = flow_staged_;
        p.staging_capacity = flow_capacity_;
      }
    } else if (r.role == "actor") {
      ActorView a;
      a.id = r.id;
      a.age_s = age;
      a.stale = stale;
      a.env_steps = r.Get(stats::actor::kEnvSteps);
      a.steps_per_s = r.Get(stats::actor::kStepsPerS);
      a.episodes = r.Get(stats::actor::kEpisodes);
      a.episode_error = a.episodes > 0 ? r.Get(stats::actor::kMeanFinalError) : -1;
      a.episode_reward = r.Get(stats::actor::kMeanEpisodeReward);
      const double sigma = r.Get(stats::actor::kNoiseSigma, -1);
      a.continuous = sigma >= 0;
      a.exploration = a.continuous ? sigma : r.Get(stats::actor::kEpsilon, -1);
      a.weights_version = r.Get(stats::actor::kWeightsVersion);
      a.flow_blocked_s = r.Get(stats::actor::kFlowBlockedS);
      a.write_timeouts = r.Get(stats::actor::kWriteTimeouts);
      a.cpu_percent = r.Get(stats::kCpuPercent, -1);
      a.final = r.Get(stats::actor::kFinal) > 0.5;
      out.actors.push_back(a);
    }
  }
  if (out.learner.present) {
    // The learner's stats can be older than an actor's (each publishes on its own period),
    // so an actor may already hold a version newer than the learner last reported: no lag.
    for (ActorView& a : out.actors) {
      a.version_lag = std::max(0.0, out.learner.weights_version - a.weights_version);
    }
  }
  return out;
}

std::string FormatText(const MonitorSnapshot& s) {
  std::string t = "camrl monitor: experiment '" + s.experiment + "' on DDS domain " + std::to_string(s.domain) +
                  "   watching " + cli::FormatSeconds(s.elapsed_s) + "\n";
  if (!s.anything_heard()) {
    return t + "  nothing heard yet: start it with `camrl run --config FILE`, or check --experiment and --domain\n";
  }
  const LearnerView& l = s.learner;
  if (l.present) {
    t += "learner  upd " + cli::FormatCount(l.updates) + "/" + cli::FormatCount(l.total_updates) + Fmt("  %.1f/s", l.updates_per_s) +
         Fmt("  loss %.4g  mean Q %.3g", l.loss, l.mean_q) + "  weights v" + cli::FormatCount(l.weights_version) +
         "  ETA " + cli::FormatSeconds(l.eta_s) + Cpu(l.cpu_percent) + Age(l.stale, l.age_s) + "\n";
    if (l.has_eval) {
      t += "         last eval @" + cli::FormatCount(l.eval_update) +
           Fmt(l.eval_dcs ? ": tilt %.2f pan %.2f deg" : ": position %.2f zoom %.2f px", l.eval_a, l.eval_b) +
           Fmt("  final error %.4f", l.eval_final_error);
      if (l.best_update >= 0) t += Fmt("  best %.3f @%.0f", l.best_score, l.best_update);
      t += "\n";
    } else {
      t += "         last eval: none yet\n";
    }
  } else {
    t += "learner  not heard from yet\n";
  }
  const ReplayView& p = s.replay;
  if (p.present) {
    t += "replay   size " + cli::FormatCount(p.size) + "/" + cli::FormatCount(p.capacity) +
         Fmt(" (%.0f%%)", p.capacity > 0 ? 100 * p.size / p.capacity : 0) +
         (p.insert_rate >= 0 ? Fmt("  inserts %.0f/s", p.insert_rate) : std::string("  inserts ?/s")) +
         "  inserted " + cli::FormatCount(p.inserted) + "  sampled " + cli::FormatCount(p.sampled) +
         (p.accepting ? "  accepting chunks" : "  NOT accepting chunks (credit withheld)") + Cpu(p.cpu_percent) +
         Age(p.stale, p.age_s) +
         "\n";
    t += "         rate limiter: inserts blocked " + cli::FormatCount(p.insert_waits) + Fmt(" (%.1f s)", p.insert_blocked_s) +
         "  samples blocked " + cli::FormatCount(p.sample_waits) + Fmt(" (%.1f s)", p.sample_blocked_s) + "  staged " +
         cli::FormatCount(p.staged) + "/" + cli::FormatCount(p.staging_capacity);
    if (p.chunks_rejected > 0) t += "  REJECTED chunks " + cli::FormatCount(p.chunks_rejected);
    t += "\n";
  } else {
    t += "replay   not heard from yet\n";
  }
  if (s.actors.empty()) {
    t += "actors   none heard from yet\n";
  } else {
    const bool cont = s.actors.front().continuous;
    char h[200];
    std::snprintf(h, sizeof(h), "actor  %8s %10s %9s %8s %10s %7s %8s %4s %9s %5s\n", "steps/s", "env steps",
                  "episodes", "ep err", "ep reward", cont ? "sigma" : "eps", "weights", "lag", "flow wait", "cpu");
    t += h;
    for (const ActorView& a : s.actors) {
      char row[240];
      std::snprintf(row, sizeof(row), "%5u  %8.0f %10s %9s %8s %10.3f %7s %8s %4s %8.1fs %5s%s%s\n", a.id, a.steps_per_s,
                    cli::FormatCount(a.env_steps).c_str(), cli::FormatCount(a.episodes).c_str(),
                    a.episode_error >= 0 ? Fmt("%.4f", a.episode_error).c_str() : "-", a.episode_reward,
                    a.exploration >= 0 ? Fmt("%.3f", a.exploration).c_str() : "-",
                    ("v" + cli::FormatCount(a.weights_version)).c_str(),
                    a.version_lag >= 0 ? cli::FormatCount(a.version_lag).c_str() : "-", a.flow_blocked_s,
                    a.cpu_percent >= 0 ? Fmt("%.0f%%", a.cpu_percent).c_str() : "-", a.final ? "  [stopped]" : "",
                    a.final ? "" : Age(a.stale, a.age_s).c_str());
      t += row;
    }
  }
  if (s.stop_requested) t += "STOP requested: " + (s.stop_reason.empty() ? std::string("(no reason)") : s.stop_reason) + "\n";
  return t;
}

std::string FormatJson(const MonitorSnapshot& s) {
  using nlohmann::json;
  json j;
  j["experiment"] = s.experiment;
  j["domain"] = s.domain;
  j["elapsed_s"] = s.elapsed_s;
  j["complete"] = s.complete();
  j["missing"] = s.missing();
  j["stop_requested"] = s.stop_requested;
  j["stop_reason"] = s.stop_reason;
  j["experiment_over"] = s.experiment_over();
  const LearnerView& l = s.learner;
  if (l.present) {
    json jl = {{"updates", l.updates}, {"total_updates", l.total_updates}, {"updates_per_s", l.updates_per_s},
               {"loss", l.loss}, {"mean_q", l.mean_q}, {"weights_version", l.weights_version},
               {"eta_s", l.eta_s}, {"cpu_percent", l.cpu_percent}, {"age_s", l.age_s}, {"stale", l.stale}};
    if (l.has_eval) {
      jl["eval"] = {{"update", l.eval_update}, {"unit", l.eval_dcs ? "deg" : "px"},
                    {l.eval_dcs ? "tilt_deg" : "position_px", l.eval_a},
                    {l.eval_dcs ? "pan_deg" : "zoom_px", l.eval_b}, {"final_error", l.eval_final_error}};
    } else {
      jl["eval"] = nullptr;
    }
    jl["best_score"] = l.best_score;
    jl["best_update"] = l.best_update;
    j["learner"] = jl;
  } else {
    j["learner"] = nullptr;
  }
  const ReplayView& p = s.replay;
  if (p.present) {
    j["replay"] = {{"size", p.size}, {"capacity", p.capacity}, {"inserted", p.inserted}, {"sampled", p.sampled},
                   {"insert_rate", p.insert_rate}, {"insert_waits", p.insert_waits},
                   {"insert_blocked_s", p.insert_blocked_s}, {"sample_waits", p.sample_waits},
                   {"sample_blocked_s", p.sample_blocked_s}, {"staged", p.staged},
                   {"staging_capacity", p.staging_capacity}, {"accepting", p.accepting},
                   {"chunks_rejected", p.chunks_rejected}, {"cpu_percent", p.cpu_percent}, {"age_s", p.age_s},
                   {"stale", p.stale}};
  } else {
    j["replay"] = nullptr;
  }
  json actors = json::array();
  for (const ActorView& a : s.actors) {
    actors.push_back({{"id", a.id}, {"steps_per_s", a.steps_per_s}, {"env_steps", a.env_steps},
                      {"episodes", a.episodes}, {"episode_error", a.episode_error},
                      {"episode_reward", a.episode_reward}, {a.continuous ? "noise_sigma" : "epsilon", a.exploration},
                      {"weights_version", a.weights_version}, {"version_lag", a.version_lag},
                      {"flow_blocked_s", a.flow_blocked_s}, {"write_timeouts", a.write_timeouts},
                      {"cpu_percent", a.cpu_percent}, {"final", a.final}, {"age_s", a.age_s}, {"stale", a.stale}});
  }
  j["actors"] = actors;
  return j.dump();
}

}  // namespace camrl::monitor
