// The concrete simulators behind Env (internal to camrl_env; use MakeEnv).
#ifndef CAMRL_COMMON_ENV_SIMULATORS_H_
#define CAMRL_COMMON_ENV_SIMULATORS_H_

#include <memory>
#include <vector>

#include "common/env/crop_resize.h"
#include "common/env/env.h"
#include "common/env/rng.h"

namespace camrl::env {

// DCS: the observation is the precomputed face crop of (subject, tilt, pan).
class DcsEnv final : public Env {
 public:
  DcsEnv(std::shared_ptr<const EnvData> data, const EnvOptions& options);
  EnvKind kind() const override { return EnvKind::kDcs; }
  void Reset(std::uint64_t episode_seed) override;
  StepResult Step(const Action& action) override;
  void Observe(std::uint8_t* frame, float* tensor) const override;
};

// CCS, discrete or continuous: the 512x512 frame is built at reset (background colour
// plus the pasted scene, or EnvOptions::scenery's randomised frame); the observation is its
// window, offset by the shake if any, resized to 64x64.
class CcsEnv final : public Env {
 public:
  CcsEnv(std::shared_ptr<const EnvData> data, const EnvOptions& options, bool continuous);
  EnvKind kind() const override { return continuous_ ? EnvKind::kCcsCont : EnvKind::kCcs; }
  void Reset(std::uint64_t episode_seed) override;
  StepResult Step(const Action& action) override;
  void Observe(std::uint8_t* frame, float* tensor) const override;

  // The current 512x512x3 frame (for the benchmark's baseline and for tests).
  const std::uint8_t* frame_pixels() const { return frame_.data(); }

 private:
  // Draws the next view offset of the shake.
  void Shake();

  bool continuous_;
  std::vector<std::uint8_t> frame_;  // kCcsFrameSide^2 * 3
  const CropResizer* resizer_;
  // The shake: its amplitude this episode, its stream, the current view offset.
  int shake_amplitude_ = 0;
  Rng shake_rng_{0};
  int shake_dx_ = 0, shake_dy_ = 0;
};

// The shared sampling tables for every z in [kCcsMinZoom, kCcsMaxZoom] (built once).
const CropResizer& CcsResizer();

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_SIMULATORS_H_
