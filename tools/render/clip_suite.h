// A suite of test clips for `camrl control`: the persons' CCS pictures composited on
// backdrops and at face widths the simulator (and its randomiser) never shows, moving along
// known paths, each clip written as a video plus the face's true position and width per
// frame; and the figures of an agent's track against that truth.
//
// The backdrops are families ccs_scenery.h does not draw: a flat grey canvas (what a studio
// wall looks like), a checkerboard of tiles and a plaid of sinusoidal stripes. Face widths run
// from below the randomiser's usual range to above it. A clip is 960x540 (a 16:9 video), so
// `camrl control` letterboxes it to the 512x512 CCS frame at a scale of 0.533.
#ifndef CAMRL_COMMON_RENDER_CLIP_SUITE_H_
#define CAMRL_COMMON_RENDER_CLIP_SUITE_H_

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/env/env_data.h"
#include "tools/render/camera_control.h"
#include "common/status.h"

namespace camrl::render {

inline constexpr int kClipWidth = 960, kClipHeight = 540;

enum class ClipBackdrop { kGrey, kChecker, kStripes };
const char* ClipBackdropName(ClipBackdrop b);

enum class ClipPath {
  kLine,    // from (x0, y0) to (x1, y1), eased in and out (cosine)
  kCircle,  // one turn about (x0, y0) of radius x1, starting at angle y1 (radians)
};

struct ClipSpec {
  std::string name;  // the clip's directory name
  ClipBackdrop backdrop = ClipBackdrop::kGrey;
  int subject = 0;  // index into EnvData::subjects
  int pose = 0;     // index into EnvSubject::ccs
  double face_width = 57;  // video pixels
  ClipPath path = ClipPath::kLine;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // video pixels (see ClipPath)
  int frames = 200;
  std::uint64_t seed = 1;  // the backdrop's colours and phase
};

// Six clips (grey, checker, stripes x lines and circles; face widths 40, 57, 75, 100, 160,
// 230 video px, i.e. 21-123 px in the CCS frame), cycling over the data's subjects, each of
// `frames` frames; poses and backdrop colours drawn from `seed`.
std::vector<ClipSpec> StandardClipSuite(const env::EnvData& data, int frames, std::uint64_t seed);

// The backdrop of a clip (static over its frames), kClipWidth x kClipHeight BGR.
cv::Mat PaintClipBackdrop(const ClipSpec& spec);
// The path's face centre at `frame`, video pixels, before whole-pixel placement.
cv::Point2d ClipPathAt(const ClipSpec& spec, int frame);
// Frame `frame`: the backdrop with `image`'s picture pasted (feathered) so its face box is
// spec.face_width wide and centred on the path; `truth` gets where the face landed.
cv::Mat RenderClipFrame(const ClipSpec& spec, const env::CcsImage& image, const cv::Mat& backdrop, int frame,
                        FaceTruth* truth);

// Writes DIR/clip.avi (Motion-JPEG) and DIR/truth.csv ("frame,face_x,face_y,face_width").
Status WriteClip(const ClipSpec& spec, const env::EnvData& data, const std::string& dir);
// Reads a truth.csv; errors name the file and the line.
StatusOr<std::vector<FaceTruth>> ReadTruthCsv(const std::string& path);

// An agent's track against the truth, one value per frame and its median:
//   position: |window centre - face centre|, x plus y (CCS's L1), in video pixels and in face
//             widths;
//   zoom:     |z - 96|, the window half-size against the paper's target, in CCS frame pixels.
struct TrackScore {
  int frames = 0;
  double position_px = 0, position_widths = 0, zoom_px = 0;
};
// InvalidArgument when the track and the truth differ in length.
StatusOr<TrackScore> ScoreTrack(const std::vector<WindowAtFrame>& track, const std::vector<FaceTruth>& truth);

}  // namespace camrl::render

#endif  // CAMRL_COMMON_RENDER_CLIP_SUITE_H_
