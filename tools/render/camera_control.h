// A trained camera agent (CCS discrete or continuous) steering its crop window over the
// frames of a real video, exactly as in the Camera Control Simulator:
//
//   1. every video frame is letterboxed to the CCS 512x512 frame: scaled (INTER_AREA) so its
//      longer side is 512, centred, and the rest painted with the background colour CCS uses
//      (the per-channel mean of the 5x5 patch at rows/cols 5..9 of the scaled image);
//   2. the window (cx, cy, z) is cropped and resized to the 64x64 observation by the CCS
//      crop kernel (common/env/crop_resize.h, the simulator's own tables);
//   3. the agent acts and the window moves by env::NextState (same steps and clamping);
//      `actions_per_frame` actions per video frame, each on a fresh crop of that frame.
//
// The output video shows the letterboxed frame with the window next to the close-up the
// window produces (the window's pixels resized to 512x512), the agent's 64x64 view inset.
#ifndef CAMRL_TOOLS_RENDER_CAMERA_CONTROL_H_
#define CAMRL_TOOLS_RENDER_CAMERA_CONTROL_H_

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/env/agent.h"
#include "common/env/env.h"
#include "common/status.h"

namespace camrl::render {

// Where a video frame lands in the 512x512 CCS frame: frame pixel = video pixel * scale + offset.
struct Letterbox {
  double scale = 1;
  int offset_x = 0, offset_y = 0;
  int width = 0, height = 0;  // of the scaled video inside the 512x512 frame
};
// InvalidArgument for an empty size.
StatusOr<Letterbox> FitToCcsFrame(int video_width, int video_height);
// Writes the letterboxed 512x512x3 BGR frame into `ccs_frame` (at least
// 512*512*3 + kCropResizeReadAhead bytes, for the crop kernel). `video_frame` is 8-bit BGR.
void LetterboxInto(const cv::Mat& video_frame, const Letterbox& box, std::uint8_t* ccs_frame);

// The face in one video frame, video pixels: its box centre and width (a generated clip's
// truth, clip_suite.h).
struct FaceTruth {
  int frame = 0;
  double x = 0, y = 0, width = 0;
};

struct ControlOptions {
  // Initial window, clamped as CCS clamps (z to [64, 192], then the centre to the margin).
  // Default: the widest view, centred, which is what the trained agents start by doing.
  int start_cx = 256, start_cy = 256, start_z = env::kCcsMaxZoom;
  int actions_per_frame = 1;   // agent steps per video frame (>= 1)
  int max_frames = 0;          // stop after this many frames (0: the whole video)
  std::string track_csv;       // if set: one line per frame with the window (see below)
  // If not null: the face per frame (at least as many as the frames run). The state's face
  // centre (fx, fy) is then the truth's, so the oracle agent can run, and the track CSV has
  // the truth and the errors beside the window.
  const std::vector<FaceTruth>* truth = nullptr;
};

// One line of the track: the window after the frame's actions, in the 512x512 frame and in
// the video's own pixels.
struct WindowAtFrame {
  int frame = 0;
  int cx = 0, cy = 0, z = 0;
  double video_cx = 0, video_cy = 0, video_half = 0;
};

struct ControlResult {
  int frames = 0;                // video frames processed
  int agent_steps = 0;           // actions taken
  double total_seconds = 0;      // decode + letterbox + agent + drawing + encoding
  double agent_seconds = 0;      // crop + network + window update only
  int video_width = 0, video_height = 0;
  double video_fps = 0;          // of the input (the output uses the same)
  Letterbox letterbox;
  std::vector<WindowAtFrame> track;
};

// Runs `agent` (acting on `kind`, ccs or ccs-cont) over the video `in_path`, writing `out_path`
// (.avi or .mp4; "" writes no video). Errors name the file: unreadable video, no frames,
// output not writable, fewer truth lines than frames.
StatusOr<ControlResult> ControlVideo(env::EnvKind kind, env::Agent& agent, const std::string& in_path,
                                     const std::string& out_path, const ControlOptions& options);

// "frame,cx,cy,z,video_cx,video_cy,video_half\n" then one line per frame; with `truth`, also
// face_x,face_y,face_width (video px), position_error (|dx| + |dy|, video px) and zoom_error
// (|z - 96|, frame px).
Status WriteTrackCsv(const std::string& path, const std::vector<WindowAtFrame>& track,
                     const std::vector<FaceTruth>* truth = nullptr);

}  // namespace camrl::render

#endif  // CAMRL_TOOLS_RENDER_CAMERA_CONTROL_H_
