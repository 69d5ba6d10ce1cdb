// Domain randomisation of the Camera Control Simulator's frames. The paper's CCS always shows
// the person's 256x256 picture, at its own scale, on the picture's uniform background colour,
// and an agent trained on it knows nothing else: on video (another backdrop, a smaller face)
// it does not find the face. These options vary what the frame looks like per episode while
// the camera, the face centre, the dynamics and the error stay the paper's:
//
//   background  a procedural backdrop instead of the uniform colour (a two-colour gradient,
//               smooth colour noise, or clutter of rectangles, ellipses and lines; blurred by
//               a random amount, with fine grain); the picture is then blended in through a
//               feathered ellipse around the head, so its own square backdrop is no giveaway;
//   face width  the picture scaled about the face centre so the face box is W frame px wide;
//   photometry  brightness offset, contrast about mid-grey, a gain per colour channel;
//   shake       the observed window offset by a few pixels, redrawn every step (the state,
//               and so the error and the reward, are not moved).
//
// Everything is drawn from the episode seed (a stream separate from the paper's draws, so
// the initial state of a seed is the same with and without randomisation). With every option
// at its default the frame is painted exactly as without this file.
#ifndef CAMRL_COMMON_ENV_CCS_SCENERY_H_
#define CAMRL_COMMON_ENV_CCS_SCENERY_H_

#include <cstdint>

#include "common/env/env_data.h"
#include "common/env/rng.h"
#include "common/status.h"

namespace camrl::env {

// Mirrors the config's env.randomise (idl/config.proto), which documents each field.
struct SceneryOptions {
  float background_prob = 0;  // [0, 1]: chance an episode gets a procedural backdrop
  float face_width_min = 0;   // frame px; both 0: the picture's own scale
  float face_width_max = 0;   // frame px, in [kMinFaceWidth, kMaxFaceWidth], >= min
  float brightness = 0;       // levels, [0, 100]: offset uniform in [-b, b]
  float contrast = 0;         // [0, 0.9]: factor uniform in [1 - c, 1 + c]
  float colour = 0;           // [0, 0.5]: per-channel gain uniform in [1 - g, 1 + g]
  int shake_px = 0;           // [0, 20]: per-episode amplitude in [0, s], per-step offset

  bool Any() const {
    return background_prob > 0 || face_width_max > 0 || brightness > 0 || contrast > 0 || colour > 0 ||
           shake_px > 0;
  }
};
inline constexpr float kMinFaceWidth = 16, kMaxFaceWidth = 200;
// At most the CCS margin: a shaken window never leaves the 512x512 frame.
inline constexpr int kMaxShakePx = 20;

// InvalidArgument naming the field (as env.randomise.NAME) and its allowed range.
Status ValidateSceneryOptions(const SceneryOptions& options);

// What one episode drew.
struct SceneryDraw {
  bool textured = false;
  std::uint64_t texture_seed = 0;
  double face_scale = 1;  // picture pixels -> frame pixels
  double brightness = 0, contrast = 1;
  double gain[3] = {1, 1, 1};
  int shake_amplitude = 0;
};
SceneryDraw DrawScenery(const SceneryOptions& options, const CcsImage& image, Rng* rng);

// Paints the kCcsFrameSide^2 frame for `draw`: backdrop, the picture with its face centre at
// (face_x, face_y), photometry.
void PaintScenery(const CcsImage& image, float face_x, float face_y, const SceneryDraw& draw,
                  std::uint8_t* frame);

// A procedural backdrop (see the file comment) over a width x height BGR canvas.
void PaintProceduralBackdrop(std::uint64_t seed, int width, int height, std::uint8_t* canvas);

// Where PasteScene put the face: its box centre and width in canvas pixels (the requested
// centre and scale up to the whole-pixel placement and size of the scaled picture).
struct PlacedFace {
  double x = 0, y = 0, width = 0, height = 0;
};

// Pastes `image`'s picture scaled by `scale` with its face centre at (face_x, face_y) into a
// width x height BGR canvas, clipped to it; `feathered`: blended through the ellipse around
// the head (semi-axes 1.1 face widths and 1.4 face heights, edge feathered over 0.3 face widths),
// else the whole square. REQUIRES: image.face_w > 0 when feathered.
PlacedFace PasteScene(const CcsImage& image, double scale, double face_x, double face_y, bool feathered,
                int width, int height, std::uint8_t* canvas);

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_CCS_SCENERY_H_
