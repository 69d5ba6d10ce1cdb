#include "tools/render/camera_control.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "common/env/crop_resize.h"
#include "common/env/simulators.h"
#include "tools/render/episode_pictures.h"
#include "tools/render/episode_record.h"
#include "tools/render/image_files.h"

namespace camrl::render {
namespace {

constexpr int kSide = env::kCcsFrameSide;
constexpr int kCaptionHeight = 44;
constexpr int kInsetSide = 128;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Any 8-bit frame OpenCV decodes, as 3-channel BGR.
cv::Mat AsBgr(const cv::Mat& frame) {
  if (frame.type() == CV_8UC3) return frame;
  cv::Mat bgr;
  if (frame.channels() == 1) {
    cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  } else if (frame.channels() == 4) {
    cv::cvtColor(frame, bgr, cv::COLOR_BGRA2BGR);
  } else {
    frame.convertTo(bgr, CV_8UC3);
  }
  return bgr;
}

cv::Mat DrawControlFrame(const cv::Mat& frame512, const std::uint8_t* agent_view,
                         const env::EnvState& s, int frame_index, const std::string& action,
                         const WindowAtFrame& w) {
  cv::Mat out(kSide + kCaptionHeight, 2 * kSide, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat left = out(cv::Rect(0, 0, kSide, kSide));
  frame512.copyTo(left);
  DrawWindow(&left, s.cx, s.cy, s.z, cv::Scalar(60, 200, 60), 2);
  cv::Mat right = out(cv::Rect(kSide, 0, kSide, kSide));
  cv::resize(frame512(cv::Rect(s.cx - s.z, s.cy - s.z, 2 * s.z, 2 * s.z)), right, right.size(), 0, 0,
             cv::INTER_LINEAR);
  cv::Mat inset = right(cv::Rect(kSide - kInsetSide - 4, kSide - kInsetSide - 4, kInsetSide, kInsetSide));
  UpscaleObservation(agent_view, kInsetSide).copyTo(inset);
  cv::rectangle(right, cv::Rect(kSide - kInsetSide - 5, kSide - kInsetSide - 5, kInsetSide + 2, kInsetSide + 2),
                cv::Scalar(255, 255, 255), 1);
  char line1[160], line2[160];
  std::snprintf(line1, sizeof line1, "frame %d   window (%d, %d) z %d   last action %s", frame_index,
                s.cx, s.cy, s.z, action.c_str());
  std::snprintf(line2, sizeof line2,
                "in video pixels: centre (%.0f, %.0f) half-size %.0f   inset: the agent's 64x64 view",
                w.video_cx, w.video_cy, w.video_half);
  cv::Mat band = CaptionBand({line1, line2}, 2 * kSide, 0.45);
  const int h = std::min(band.rows, kCaptionHeight);
  band(cv::Rect(0, 0, 2 * kSide, h)).copyTo(out(cv::Rect(0, kSide, 2 * kSide, h)));
  return out;
}

}  // namespace

StatusOr<Letterbox> FitToCcsFrame(int video_width, int video_height) {
  if (video_width <= 0 || video_height <= 0) {
    return InvalidArgumentError("video frame has an empty size");
  }
  Letterbox box;
  box.scale = static_cast<double>(kSide) / std::max(video_width, video_height);
  box.width = std::clamp(static_cast<int>(std::lround(video_width * box.scale)), 1, kSide);
  box.height = std::clamp(static_cast<int>(std::lround(video_height * box.scale)), 1, kSide);
  box.offset_x = (kSide - box.width) / 2;
  box.offset_y = (kSide - box.height) / 2;
  return box;
}

void LetterboxInto(const cv::Mat& video_frame, const Letterbox& box, std::uint8_t* ccs_frame) {
  cv::Mat scaled;
  if (video_frame.cols == box.width && video_frame.rows == box.height) {
    scaled = video_frame;
  } else {
    cv::resize(video_frame, scaled, cv::Size(box.width, box.height), 0, 0, cv::INTER_AREA);
  }
  cv::Mat frame(kSide, kSide, CV_8UC3, ccs_frame);
  if (box.width < kSide || box.height < kSide) {
    // The CCS background colour: the mean of the 5x5 patch at rows/cols 5..9.
    const cv::Rect patch = scaled.cols >= 10 && scaled.rows >= 10
                               ? cv::Rect(5, 5, 5, 5)
                               : cv::Rect(0, 0, scaled.cols, scaled.rows);
    const cv::Scalar mean = cv::mean(scaled(patch));
    frame.setTo(cv::Scalar(std::lround(mean[0]), std::lround(mean[1]), std::lround(mean[2])));
  }
  scaled.copyTo(frame(cv::Rect(box.offset_x, box.offset_y, box.width, box.height)));
}

StatusOr<ControlResult> ControlVideo(env::EnvKind kind, env::Agent& agent, const std::string& in_path,
                                     const std::string& out_path, const ControlOptions& options) {
  if (kind == env::EnvKind::kDcs) {
    return InvalidArgumentError("camrl control steers a camera window: the agent must be a ccs or "
                                "ccs-cont one, not dcs");
  }
  if (options.actions_per_frame < 1) return InvalidArgumentError("--actions-per-frame must be >= 1");
  if (options.max_frames < 0) return InvalidArgumentError("--max-frames must be >= 0");
  const Clock::time_point start = Clock::now();
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<VideoReader> video, VideoReader::Open(in_path));
  cv::Mat raw;
  video->Read(&raw);  // Open has read and kept the first frame
  ControlResult result;
  result.video_width = raw.cols;
  result.video_height = raw.rows;
  result.video_fps = video->fps();
  CAMRL_ASSIGN_OR_RETURN(result.letterbox, FitToCcsFrame(raw.cols, raw.rows));
  const Letterbox& box = result.letterbox;
  std::unique_ptr<VideoFile> out;
  if (!out_path.empty()) {
    CAMRL_ASSIGN_OR_RETURN(out, VideoFile::Create(out_path, result.video_fps,
                                                  cv::Size(2 * kSide, kSide + kCaptionHeight)));
  }

  std::vector<std::uint8_t> frame(std::size_t{kSide} * kSide * 3 + env::kCropResizeReadAhead);
  cv::Mat frame512(kSide, kSide, CV_8UC3, frame.data());
  std::vector<std::uint8_t> observation(kFrameBytes);
  std::vector<float> tensor(kFrameBytes);
  const env::CropResizer& resizer = env::CcsResizer();

  env::EnvState s;
  s.cx = options.start_cx;
  s.cy = options.start_cy;
  s.z = options.start_z;
  s = env::NextState(kind, s, env::Action());  // "stay": applies the CCS clamping only
  s.fx = s.fy = std::nanf("");                 // no ground truth in a real video
  env::Action action;
  std::string action_label = "none";

  do {
    if (raw.cols != result.video_width || raw.rows != result.video_height) {
      cv::resize(raw, raw, cv::Size(result.video_width, result.video_height));
    }
    LetterboxInto(AsBgr(raw), box, frame.data());
    if (options.truth != nullptr) {
      if (result.frames >= static_cast<int>(options.truth->size())) {
        return InvalidArgumentError(in_path + ": the truth has " + std::to_string(options.truth->size()) +
                                    " frames and the video more");
      }
      const FaceTruth& t = (*options.truth)[result.frames];
      s.fx = static_cast<float>(t.x * box.scale + box.offset_x);
      s.fy = static_cast<float>(t.y * box.scale + box.offset_y);
    }
    const Clock::time_point agent_start = Clock::now();
    for (int k = 0; k < options.actions_per_frame; ++k) {
      const std::uint8_t* origin = frame.data() + ((s.cy - s.z) * kSide + (s.cx - s.z)) * 3;
      resizer.Run(origin, kSide * 3, 2 * s.z, observation.data(), tensor.data());
      env::AgentInput input{kind, 1, tensor.data(), observation.data(), &s};
      Status st = agent.Act(input, &action);
      if (!st.ok()) return st.WithContext("agent " + agent.name());
      s = env::NextState(kind, s, action);
      ++result.agent_steps;
    }
    result.agent_seconds += Seconds(agent_start, Clock::now());
    action_label = ActionLabel(kind, action);

    WindowAtFrame w;
    w.frame = result.frames;
    w.cx = s.cx;
    w.cy = s.cy;
    w.z = s.z;
    w.video_cx = (s.cx - box.offset_x) / box.scale;
    w.video_cy = (s.cy - box.offset_y) / box.scale;
    w.video_half = s.z / box.scale;
    result.track.push_back(w);
    if (out != nullptr) {
      CAMRL_RETURN_IF_ERROR(
          out->Write(DrawControlFrame(frame512, observation.data(), s, result.frames, action_label, w)));
    }
    ++result.frames;
    if (options.max_frames > 0 && result.frames >= options.max_frames) break;
  } while (video->Read(&raw));
  if (out != nullptr) out->Close();
  result.total_seconds = Seconds(start, Clock::now());
  if (!options.track_csv.empty()) {
    CAMRL_RETURN_IF_ERROR(WriteTrackCsv(options.track_csv, result.track, options.truth));
  }
  return result;
}

Status WriteTrackCsv(const std::string& path, const std::vector<WindowAtFrame>& track,
                     const std::vector<FaceTruth>* truth) {
  std::ofstream f(path);
  if (!f) return UnavailableError(path + ": cannot create the track file (is the directory writable?)");
  f << "frame,cx,cy,z,video_cx,video_cy,video_half"
    << (truth != nullptr ? ",face_x,face_y,face_width,position_error,zoom_error\n" : "\n");
  char line[256];
  for (const WindowAtFrame& w : track) {
    int n = std::snprintf(line, sizeof line, "%d,%d,%d,%d,%.2f,%.2f,%.2f", w.frame, w.cx, w.cy, w.z, w.video_cx,
                          w.video_cy, w.video_half);
    if (truth != nullptr && w.frame < static_cast<int>(truth->size())) {
      const FaceTruth& t = (*truth)[w.frame];
      std::snprintf(line + n, sizeof line - n, ",%.2f,%.2f,%.2f,%.2f,%d", t.x, t.y, t.width,
                    std::abs(w.video_cx - t.x) + std::abs(w.video_cy - t.y), std::abs(w.z - env::kCcsTargetZoom));
    }
    f << line << "\n";
  }
  f.flush();
  if (!f) return UnavailableError(path + ": write failed (disk full?)");
  return Status::Ok();
}

}  // namespace camrl::render
