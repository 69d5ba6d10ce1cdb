#include <cstring>

#include "common/env/ccs_scenery.h"
#include "common/env/rng.h"
#include "common/env/simulators.h"

namespace camrl::env {
namespace {
// The randomisation's draws come from their own stream of the episode seed, so the paper's
// draws (subject, pose, offset, window) of a seed are the same with and without them.
constexpr std::uint64_t kSceneryStream = 0x5CE7E4D0A1B2C3F5ull;
}  // namespace

const CropResizer& CcsResizer() {
  static const CropResizer resizer(kCcsMinZoom, kCcsMaxZoom);  // immutable after init
  return resizer;
}

CcsEnv::CcsEnv(std::shared_ptr<const EnvData> data, const EnvOptions& options, bool continuous)
    : Env(std::move(data), options,
          options.episode_length > 0 ? options.episode_length : DefaultEpisodeLength(EnvKind::kCcs)),
      continuous_(continuous),
      frame_(static_cast<std::size_t>(kCcsFrameSide) * kCcsFrameSide * 3 + kCropResizeReadAhead),
      resizer_(&CcsResizer()) {
  Reset(0);
}

void CcsEnv::Reset(std::uint64_t episode_seed) {
  Rng rng(episode_seed);
  state_ = EnvState();
  state_.subject = rng.Uniform(0, static_cast<int>(data_->subjects.size()));
  const EnvSubject& subject = data_->subjects[state_.subject];
  const CcsImage& image = subject.ccs[rng.Uniform(0, kCcsNumPoses)];
  state_.tilt = image.tilt;
  state_.pan = image.pan;
  const int max_offset = kCcsFrameSide - data::kSceneSide;  // 256, inclusive
  state_.offset_x = rng.Uniform(0, max_offset + 1);
  state_.offset_y = rng.Uniform(0, max_offset + 1);
  state_.z = rng.Uniform(kCcsMinZoom, kCcsMaxZoom + 1);
  state_.cx = rng.Uniform(state_.z + kCcsMargin, kCcsFrameSide - state_.z - kCcsMargin);
  state_.cy = rng.Uniform(state_.z + kCcsMargin, kCcsFrameSide - state_.z - kCcsMargin);
  state_.fx = state_.offset_x + image.face_cx;
  state_.fy = state_.offset_y + image.face_cy;
  error_ = CcsError(state_.cx, state_.cy, state_.z, state_.fx, state_.fy);
  shake_amplitude_ = shake_dx_ = shake_dy_ = 0;
  if (options_.scenery.Any()) {
    Rng scenery_rng(episode_seed ^ kSceneryStream);
    const SceneryDraw draw = DrawScenery(options_.scenery, image, &scenery_rng);
    PaintScenery(image, state_.fx, state_.fy, draw, frame_.data());
    shake_amplitude_ = draw.shake_amplitude;
    shake_rng_ = Rng(scenery_rng.Next());
    Shake();
    return;
  }

  // Paint the frame: background everywhere, the scene at the offset.
  std::uint8_t* f = frame_.data();
  const std::uint8_t b = image.background[0], g = image.background[1], r = image.background[2];
  for (int i = 0; i < kCcsFrameSide * kCcsFrameSide; ++i) {
    f[3 * i] = b;
    f[3 * i + 1] = g;
    f[3 * i + 2] = r;
  }
  const int row_bytes = data::kSceneSide * 3;
  for (int y = 0; y < data::kSceneSide; ++y) {
    std::memcpy(f + ((state_.offset_y + y) * kCcsFrameSide + state_.offset_x) * 3,
                image.scene.data() + y * row_bytes, row_bytes);
  }
}

StepResult CcsEnv::Step(const Action& action) {
  CAMRL_CHECK(state_.step < episode_length_);
  const float previous = error_;
  state_ = NextState(kind(), state_, action, options_.max_continuous_action, options_.round_to_nearest);
  error_ = CcsError(state_.cx, state_.cy, state_.z, state_.fx, state_.fy);
  if (shake_amplitude_ > 0) Shake();
  return {ComputeReward(options_.reward, error_, previous), error_, state_.step >= episode_length_};
}

void CcsEnv::Shake() {
  shake_dx_ = shake_rng_.Uniform(-shake_amplitude_, shake_amplitude_ + 1);
  shake_dy_ = shake_rng_.Uniform(-shake_amplitude_, shake_amplitude_ + 1);
}

void CcsEnv::Observe(std::uint8_t* frame, float* tensor) const {
  // The shake (at most the CCS margin) keeps the window inside the frame.
  const int left = state_.cx + shake_dx_ - state_.z, top = state_.cy + shake_dy_ - state_.z;
  const std::uint8_t* origin = frame_.data() + (top * kCcsFrameSide + left) * 3;
  resizer_->Run(origin, kCcsFrameSide * 3, 2 * state_.z, frame, tensor);
}

}  // namespace camrl::env
