#include "common/env/evaluate.h"

#include <cmath>
#include <cstdio>
#include <map>


#include <nlohmann/json.hpp>

#include "common/data/dataset.h"
#include "common/env/rng.h"

namespace camrl::env {

std::uint64_t EvalEpisodeSeed(std::uint64_t seed, int episode) {
  std::uint64_t s = seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(episode);
  SplitMix64(&s);
  return SplitMix64(&s);
}

std::string InitialPoseRegion(EnvKind kind, int tilt, int pan) {
  const int pan_band = kind == EnvKind::kDcs ? 45 : 15;
  std::string region = std::abs(tilt) <= 15 ? "tilt<=15" : "tilt>15";
  region += std::abs(pan) <= pan_band ? " pan<=" : " pan>";
  return region + std::to_string(pan_band);
}

namespace {

// Adds one episode's final state to a group (sums; Finish divides).
void AddEpisode(const EnvState& s, float final_error, EvalGroup* g) {
  ++g->episodes;
  g->tilt_error_deg += std::abs(s.tilt);
  g->pan_error_deg += std::abs(s.pan);
  g->position_error_px += std::abs(s.cx - s.fx) + std::abs(s.cy - s.fy);
  g->zoom_error_px += std::abs(s.z - kCcsTargetZoom);
  g->mean_final_error += final_error;
}

void Finish(EvalGroup* g) {
  const double e = g->episodes;
  g->tilt_error_deg /= e;
  g->pan_error_deg /= e;
  g->position_error_px /= e;
  g->zoom_error_px /= e;
  g->mean_final_error /= e;
}

// Per person and per region, from the initial and final states.
void Breakdown(EnvKind kind, const EnvData& data, const std::vector<float>& final_errors, EvalResult* r) {
  std::map<int, EvalGroup> persons;
  std::map<std::string, EvalGroup> regions;
  for (std::size_t i = 0; i < r->final_states.size(); ++i) {
    const EnvState& start = r->initial_states[i];
    const int person = data.subjects[start.subject].person;
    EvalGroup& p = persons[person];
    p.key = data::FormatPersonList({person});
    AddEpisode(r->final_states[i], final_errors[i], &p);
    const std::string region = InitialPoseRegion(kind, start.tilt, start.pan);
    EvalGroup& g = regions[region];
    g.key = region;
    AddEpisode(r->final_states[i], final_errors[i], &g);
  }
  for (auto& [person, g] : persons) {
    Finish(&g);
    r->per_person.push_back(g);
  }
  for (int tilt : {0, 30}) {
    for (int pan : {0, 90}) {
      auto it = regions.find(InitialPoseRegion(kind, tilt, pan));
      if (it == regions.end()) continue;
      Finish(&it->second);
      r->per_region.push_back(it->second);
    }
  }
}

nlohmann::ordered_json GroupsJson(EnvKind kind, const std::vector<EvalGroup>& groups) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const EvalGroup& g : groups) {
    nlohmann::ordered_json o;
    o["episodes"] = g.episodes;
    if (kind == EnvKind::kDcs) {
      o["tilt_error_deg"] = g.tilt_error_deg;
      o["pan_error_deg"] = g.pan_error_deg;
    } else {
      o["position_error_px"] = g.position_error_px;
      o["zoom_error_px"] = g.zoom_error_px;
    }
    o["mean_final_error"] = g.mean_final_error;
    j[g.key] = o;
  }
  return j;
}

}  // namespace

std::string EvalGroupsJson(EnvKind kind, const std::vector<EvalGroup>& groups) {
  return GroupsJson(kind, groups).dump();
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
  std::vector<float> final_errors;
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
      final_errors.push_back(envs[i]->error());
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
  Breakdown(kind, *data, final_errors, &result);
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
  j["per_person"] = GroupsJson(r.kind, r.per_person);
  j["per_region"] = GroupsJson(r.kind, r.per_region);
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
  const bool dcs = r.kind == EnvKind::kDcs;
  for (const auto& [title, groups] : {std::pair{"person", &r.per_person}, std::pair{"initial pose", &r.per_region}}) {
    if (groups->empty()) continue;
    std::snprintf(buf, sizeof buf, "  per %-18s episodes  %s  final error\n", title,
                  dcs ? "tilt/pan (deg)" : "position/zoom (px)");
    out += buf;
    for (const EvalGroup& g : *groups) {
      std::snprintf(buf, sizeof buf, "    %-18s %8d  %7.2f / %-7.2f  %8.4f\n", g.key.c_str(), g.episodes,
                    dcs ? g.tilt_error_deg : g.position_error_px, dcs ? g.pan_error_deg : g.zoom_error_px,
                    g.mean_final_error);
      out += buf;
    }
  }
  return out;
}

}  // namespace camrl::env
