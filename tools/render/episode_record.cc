#include "tools/render/episode_record.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "common/env/evaluate.h"
#include "common/env/simulators.h"

namespace camrl::render {
namespace {

void CaptureState(const env::Env& env, EpisodeStep* step) {
  env.Observe(step->observation.data(), nullptr);
  step->state = env.state();
  step->error = env.error();
}

}  // namespace

StatusOr<EpisodeRecord> RecordEpisode(env::Env& env, const env::EnvData& data, env::Agent& agent,
                                      std::uint64_t seed, int episode) {
  EpisodeRecord record;
  record.kind = env.kind();
  record.episode = episode;
  env.Reset(env::EvalEpisodeSeed(seed, episode));
  CAMRL_CHECK(env.state().subject >= 0 && env.state().subject < static_cast<int>(data.subjects.size()));
  const env::EnvSubject& subject = data.subjects[env.state().subject];
  record.person = subject.person;
  record.series = subject.series;
  if (record.kind != env::EnvKind::kDcs) {
    // The frame is the simulator's own (CcsEnv builds it at reset), not a re-creation.
    const auto* ccs = dynamic_cast<const env::CcsEnv*>(&env);
    CAMRL_CHECK(ccs != nullptr);
    const std::size_t bytes = std::size_t{env::kCcsFrameSide} * env::kCcsFrameSide * 3;
    record.ccs_frame.assign(ccs->frame_pixels(), ccs->frame_pixels() + bytes);
  }
  std::vector<float> tensor(kFrameBytes);
  const int length = env.episode_length();
  record.steps.resize(length + 1);
  for (int t = 0; t < length; ++t) {
    EpisodeStep& step = record.steps[t];
    CaptureState(env, &step);
    FrameToTensor(step.observation.data(), tensor.data());
    env::AgentInput input{record.kind, 1, tensor.data(), step.observation.data(), &step.state};
    Status st = agent.Act(input, &step.action);
    if (!st.ok()) return st.WithContext("agent " + agent.name());
    step.has_action = true;
    env.Step(step.action);
  }
  CaptureState(env, &record.steps[length]);
  return record;
}

std::string ActionLabel(env::EnvKind kind, const env::Action& action) {
  if (kind == env::EnvKind::kDcs) {
    static const char* kNames[] = {"stay", "tilt-", "tilt+", "pan-", "pan+"};
    return kNames[action.discrete];
  }
  if (kind == env::EnvKind::kCcs) {
    static const char* kNames[] = {"stay", "down", "up", "right", "left", "zoom in", "zoom out"};
    return kNames[action.discrete];
  }
  // The displacement NextState applies, in frame pixels (before clamping).
  int px[3];
  for (int i = 0; i < 3; ++i) {
    const float a = std::isnan(action.continuous[i]) ? 0.f : std::clamp(action.continuous[i], -1.f, 1.f);
    px[i] = static_cast<int>(20.f * a);
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "(%+d,%+d,%+d)px", px[0], px[1], px[2]);
  return buf;
}

Status WriteEpisodeCsv(const EpisodeRecord& record, const std::string& path) {
  std::ofstream f(path);
  if (!f) return UnavailableError(path + ": cannot create the file (is the directory writable?)");
  f << "t,action,a0,a1,a2,tilt,pan,cx,cy,z,fx,fy,error\n";
  const bool continuous = env::IsContinuous(record.kind);
  char line[240];
  for (std::size_t t = 0; t < record.steps.size(); ++t) {
    const EpisodeStep& step = record.steps[t];
    const env::EnvState& s = step.state;
    const int discrete = step.has_action && !continuous ? step.action.discrete : -1;
    const auto& a = step.action.continuous;
    const bool has_a = step.has_action && continuous;
    std::snprintf(line, sizeof line, "%zu,%d,%.4f,%.4f,%.4f,%d,%d,%d,%d,%d,%.1f,%.1f,%.5f\n", t, discrete,
                  has_a ? a[0] : 0.f, has_a ? a[1] : 0.f, has_a ? a[2] : 0.f, s.tilt, s.pan, s.cx, s.cy, s.z,
                  s.fx, s.fy, step.error);
    f << line;
  }
  f.flush();
  if (!f) return UnavailableError(path + ": write failed (disk full?)");
  return Status::Ok();
}

}  // namespace camrl::render
