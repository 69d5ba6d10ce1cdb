// Kind names, the errors and transitions shared by the simulators and the oracle, MakeEnv.
#include "common/env/env.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/env/enum_names.h"
#include "common/env/simulators.h"

namespace camrl::env {
namespace {

int IndexOf(const int* values, int n, int v) {
  for (int i = 0; i < n; ++i) if (values[i] == v) return i;
  return -1;
}

constexpr EnumName<EnvKind> kEnvKindNames[] = {
    {EnvKind::kDcs, "dcs"}, {EnvKind::kCcs, "ccs"}, {EnvKind::kCcsCont, "ccs-cont"}};

}  // namespace

StatusOr<EnvKind> ParseEnvKind(const std::string& name) { return ParseEnumName(kEnvKindNames, "env", name); }
const char* EnvKindName(EnvKind kind) { return EnumNameOf(kEnvKindNames, kind); }

bool IsContinuous(EnvKind kind) { return kind == EnvKind::kCcsCont; }
int NumDiscreteActions(EnvKind kind) {
  return kind == EnvKind::kDcs ? 5 : kind == EnvKind::kCcs ? 7 : 0;
}
int ContinuousActionDims(EnvKind kind) { return kind == EnvKind::kCcsCont ? 3 : 0; }
int DefaultEpisodeLength(EnvKind kind) { return kind == EnvKind::kDcs ? 50 : 100; }

float DcsError(int tilt, int pan) {
  double t = tilt / 60.0, p = pan / 90.0;
  return static_cast<float>((t * t + p * p) / 2.0);
}

float CcsError(int cx, int cy, int z, float fx, float fy) {
  double dz = (z - kCcsTargetZoom) / 128.0;
  double dx = (cx - static_cast<double>(fx)) / 256.0;
  double dy = (cy - static_cast<double>(fy)) / 256.0;
  return static_cast<float>((dz * dz + dx * dx + dy * dy) / 3.0);
}

float StateError(EnvKind kind, const EnvState& s) {
  return kind == EnvKind::kDcs ? DcsError(s.tilt, s.pan) : CcsError(s.cx, s.cy, s.z, s.fx, s.fy);
}

EnvState NextState(EnvKind kind, const EnvState& state, const Action& action, float max_action,
                   bool round_to_nearest) {
  EnvState s = state;
  s.step = state.step + 1;
  if (kind == EnvKind::kDcs) {
    CAMRL_CHECK(action.discrete >= 0 && action.discrete < 5);
    int t = IndexOf(kDcsTilts, kDcsNumTilts, s.tilt);
    int p = IndexOf(kDcsPans, kDcsNumPans, s.pan);
    CAMRL_CHECK(t >= 0 && p >= 0);
    switch (action.discrete) {
      case kDcsTiltDown: if (t > 0) --t; break;
      case kDcsTiltUp: if (t < kDcsNumTilts - 1) ++t; break;
      case kDcsPanDown: if (p > 0) --p; break;
      case kDcsPanUp: if (p < kDcsNumPans - 1) ++p; break;
      default: break;
    }
    s.tilt = kDcsTilts[t];
    s.pan = kDcsPans[p];
    return s;
  }
  if (kind == EnvKind::kCcs) {
    CAMRL_CHECK(action.discrete >= 0 && action.discrete < 7);
    switch (action.discrete) {
      case kCcsDown: s.cy += 5; break;
      case kCcsUp: s.cy -= 5; break;
      case kCcsRight: s.cx += 5; break;
      case kCcsLeft: s.cx -= 5; break;
      case kCcsZoomIn: s.z -= 10; break;
      case kCcsZoomOut: s.z += 10; break;
      default: break;
    }
  } else {
    auto clip = [max_action](float a) { return std::isnan(a) ? 0.f : std::clamp(a, -max_action, max_action); };
    // float arithmetic then truncation toward zero, as the authors' int() does (or, as a
    // diagnostic, rounding half up).
    auto move = [&](int c, float a) {
      const float v = static_cast<float>(c) + 20.f * clip(a);
      return round_to_nearest ? static_cast<int>(std::floor(v + 0.5f)) : static_cast<int>(v);
    };
    s.cx = move(s.cx, action.continuous[0]);
    s.cy = move(s.cy, action.continuous[1]);
    s.z = move(s.z, action.continuous[2]);
  }
  // Clamping order matters: z first, then the centre within the margin the new z allows.
  s.z = std::clamp(s.z, kCcsMinZoom, kCcsMaxZoom);
  const int lo = s.z + kCcsMargin, hi = kCcsFrameSide - s.z - kCcsMargin;
  s.cx = std::clamp(s.cx, lo, hi);
  s.cy = std::clamp(s.cy, lo, hi);
  return s;
}

StatusOr<std::unique_ptr<Env>> MakeEnv(EnvKind kind, std::shared_ptr<const EnvData> data,
                                       const EnvOptions& options) {
  CAMRL_RETURN_IF_ERROR(ValidateRewardOptions(options.reward));
  if (options.episode_length < 0) return InvalidArgumentError("episode_length must be >= 0");
  if (options.max_continuous_action != 1.f && options.max_continuous_action != kMaxUnclippedAction) {
    char msg[96];
    std::snprintf(msg, sizeof msg, "max_continuous_action is %g; it must be 1 or %g",
                  options.max_continuous_action, kMaxUnclippedAction);
    return InvalidArgumentError(msg);
  }
  CAMRL_RETURN_IF_ERROR(ValidateSceneryOptions(options.scenery));
  if (data == nullptr || data->subjects.empty()) {
    return FailedPreconditionError("no subjects to simulate");
  }
  if (kind == EnvKind::kDcs) {
    if (!data->has_dcs) return FailedPreconditionError("env data prepared without DCS faces");
    return std::unique_ptr<Env>(new DcsEnv(std::move(data), options));
  }
  if (!data->has_ccs) return FailedPreconditionError("env data prepared without CCS scenes");
  return std::unique_ptr<Env>(new CcsEnv(std::move(data), options, kind == EnvKind::kCcsCont));
}

}  // namespace camrl::env
