// Pictures of one recorded episode, like the paper's Figs. 5-7 (control sequences):
//
//   strip     every state of the episode, initial to final, in rows of `steps_per_strip`
//             tiles; each tile is the 64x64 observation upscaled (nearest neighbour, so the
//             agent's pixels stay visible) with three lines under it: the step and the
//             action taken from that state; DCS the drone's tilt/pan, CCS the position and
//             zoom errors; the error e (CCS also the window).
//   overview  CCS only: the 512x512 frame with the face centre, the target window, the
//             initial and final windows and the path of the window centre.
//   video     one frame per state: DCS the upscaled observation; CCS the 512x512 frame with
//             the current window next to the upscaled observation; a caption under both.
#ifndef CAMRL_TOOLS_RENDER_EPISODE_PICTURES_H_
#define CAMRL_TOOLS_RENDER_EPISODE_PICTURES_H_

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tools/render/episode_record.h"
#include "common/status.h"

namespace camrl::render {

struct PictureOptions {
  int tile_side = 128;       // a 64x64 observation is drawn this big in the strip (>= 64)
  int steps_per_strip = 10;  // tiles per row of the strip (>= 1)
  double video_fps = 10;     // frames (states) per second of the episode video
  std::string title;         // first line of the strip, e.g. "ccs-cont  agent ddpg  ..."
};

// InvalidArgument for options out of range.
Status ValidatePictureOptions(const PictureOptions& options);

// The strip described above. Its size is a function of the episode length and the options
// only (StripSize), whatever the episode.
cv::Mat DrawEpisodeStrip(const EpisodeRecord& record, const PictureOptions& options);
cv::Size StripSize(int states, const PictureOptions& options);

// CCS only (REQUIRES: record.ccs_frame is set): 512x512.
cv::Mat DrawCcsOverview(const EpisodeRecord& record);

// Video frame of state t (0 <= t < steps.size()). Size VideoFrameSize(kind).
cv::Mat DrawVideoFrame(const EpisodeRecord& record, int t);
cv::Size VideoFrameSize(env::EnvKind kind);

// Writes every state of the episode as a video (.avi or .mp4, image_files.h).
Status WriteEpisodeVideo(const EpisodeRecord& record, const std::string& path,
                         const PictureOptions& options);

// Shared drawing helpers (also used by `camrl control`).
// The 64x64 frame as a side x side image (nearest neighbour).
cv::Mat UpscaleObservation(const std::uint8_t* frame, int side);
// Lines of small white text on a black band of the given width.
cv::Mat CaptionBand(const std::vector<std::string>& lines, int width, double font_scale);
// A window (centre cx, cy, half-size z) drawn as a rectangle on a frame of the same pixels.
void DrawWindow(cv::Mat* frame, int cx, int cy, int z, const cv::Scalar& colour, int thickness);

}  // namespace camrl::render

#endif  // CAMRL_TOOLS_RENDER_EPISODE_PICTURES_H_
