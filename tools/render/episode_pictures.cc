#include "tools/render/episode_pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "tools/render/image_files.h"

namespace camrl::render {
namespace {

constexpr int kGap = 4;
constexpr int kLineHeight128 = 12;  // caption line at font 0.35 (tiles of 128)
constexpr double kTileFont128 = 0.35;
constexpr int kTitleHeight = 22;
constexpr int kVideoCaptionHeight = 44;
constexpr int kDcsVideoSide = 384;

const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kRed(40, 40, 230), kGreen(60, 200, 60), kYellow(0, 220, 240),
    kBlue(230, 160, 40), kMagenta(220, 60, 220);

double TileFont(const PictureOptions& o) { return kTileFont128 * std::max(1.0, o.tile_side / 128.0); }
int TileLineHeight(const PictureOptions& o) {
  return static_cast<int>(std::lround(kLineHeight128 * std::max(1.0, o.tile_side / 128.0)));
}
int TileCaptionHeight(const PictureOptions& o) { return 3 * TileLineHeight(o) + 4; }

std::string Fmt(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

double PositionError(const env::EnvState& s) { return std::abs(s.cx - s.fx) + std::abs(s.cy - s.fy); }
int ZoomError(const env::EnvState& s) { return std::abs(s.z - env::kCcsTargetZoom); }

// The three caption lines of state t.
std::vector<std::string> TileLines(const EpisodeRecord& r, int t) {
  const EpisodeStep& step = r.steps[t];
  const env::EnvState& s = step.state;
  std::vector<std::string> lines;
  lines.push_back("t" + std::to_string(t) + " " +
                  (step.has_action ? ActionLabel(r.kind, step.action) : std::string("final")));
  if (r.kind == env::EnvKind::kDcs) {
    lines.push_back(Fmt("tilt %+.0f pan %+.0f", s.tilt, s.pan));
    lines.push_back(Fmt("e %.3f", step.error));
  } else {
    lines.push_back(Fmt("pos %.0f zoom %.0f", PositionError(s), ZoomError(s)));
    lines.push_back(Fmt("e%.3f %.0f,%.0f z%.0f", step.error, s.cx, s.cy, s.z));
  }
  return lines;
}

void PutLines(cv::Mat* image, const std::vector<std::string>& lines, cv::Point origin,
              int line_height, double font_scale) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    cv::putText(*image, lines[i],
                cv::Point(origin.x + 3, origin.y + static_cast<int>(i + 1) * line_height - 2),
                cv::FONT_HERSHEY_SIMPLEX, font_scale, kWhite, 1, cv::LINE_AA);
  }
}

cv::Mat FrameMat(const std::vector<std::uint8_t>& pixels) {
  // A copy: the drawing must not touch the record.
  return cv::Mat(env::kCcsFrameSide, env::kCcsFrameSide, CV_8UC3,
                 const_cast<std::uint8_t*>(pixels.data()))
      .clone();
}

void DrawCross(cv::Mat* image, cv::Point p, const cv::Scalar& colour) {
  cv::drawMarker(*image, p, colour, cv::MARKER_CROSS, 14, 2, cv::LINE_AA);
}

}  // namespace

Status ValidatePictureOptions(const PictureOptions& o) {
  if (o.tile_side < 64 || o.tile_side > 1024) {
    return InvalidArgumentError("tile side must be in [64, 1024], got " + std::to_string(o.tile_side));
  }
  if (o.steps_per_strip < 1) {
    return InvalidArgumentError("steps per strip must be >= 1, got " + std::to_string(o.steps_per_strip));
  }
  if (!(o.video_fps > 0) || o.video_fps > 1000) return InvalidArgumentError("video fps must be in (0, 1000]");
  return Status::Ok();
}

cv::Mat UpscaleObservation(const std::uint8_t* frame, int side) {
  cv::Mat obs(kFrameSide, kFrameSide, CV_8UC3, const_cast<std::uint8_t*>(frame));
  cv::Mat big;
  cv::resize(obs, big, cv::Size(side, side), 0, 0, cv::INTER_NEAREST);
  return big;
}

cv::Mat CaptionBand(const std::vector<std::string>& lines, int width, double font_scale) {
  const int line_height = static_cast<int>(std::lround(34 * font_scale)) + 3;
  cv::Mat band(static_cast<int>(lines.size()) * line_height + 4, width, CV_8UC3, cv::Scalar(0, 0, 0));
  PutLines(&band, lines, cv::Point(0, 2), line_height, font_scale);
  return band;
}

void DrawWindow(cv::Mat* frame, int cx, int cy, int z, const cv::Scalar& colour, int thickness) {
  cv::rectangle(*frame, cv::Point(cx - z, cy - z), cv::Point(cx + z - 1, cy + z - 1), colour,
                thickness, cv::LINE_8);
}

cv::Size StripSize(int states, const PictureOptions& o) {
  const int cols = std::min(o.steps_per_strip, std::max(states, 1));
  const int rows = (states + cols - 1) / cols;
  return cv::Size(kGap + cols * (o.tile_side + kGap),
                  kTitleHeight + kGap + rows * (o.tile_side + TileCaptionHeight(o) + kGap));
}

cv::Mat DrawEpisodeStrip(const EpisodeRecord& r, const PictureOptions& o) {
  const int states = static_cast<int>(r.steps.size());
  const cv::Size size = StripSize(states, o);
  cv::Mat strip(size, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::putText(strip, o.title, cv::Point(kGap, kTitleHeight - 7), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              kWhite, 1, cv::LINE_AA);
  const int cols = std::min(o.steps_per_strip, std::max(states, 1));
  const int cell_h = o.tile_side + TileCaptionHeight(o) + kGap;
  for (int t = 0; t < states; ++t) {
    const int x = kGap + (t % cols) * (o.tile_side + kGap);
    const int y = kTitleHeight + kGap + (t / cols) * cell_h;
    UpscaleObservation(r.steps[t].observation.data(), o.tile_side)
        .copyTo(strip(cv::Rect(x, y, o.tile_side, o.tile_side)));
    cv::Mat caption = strip(cv::Rect(x, y + o.tile_side, o.tile_side, TileCaptionHeight(o)));
    caption.setTo(cv::Scalar(0, 0, 0));
    PutLines(&caption, TileLines(r, t), cv::Point(0, 2), TileLineHeight(o), TileFont(o));
  }
  return strip;
}

cv::Mat DrawCcsOverview(const EpisodeRecord& r) {
  CAMRL_CHECK(!r.ccs_frame.empty() && !r.steps.empty());
  cv::Mat frame = FrameMat(r.ccs_frame);
  const env::EnvState& first = r.steps.front().state;
  const env::EnvState& last = r.steps.back().state;
  const cv::Point face(static_cast<int>(std::lround(first.fx)), static_cast<int>(std::lround(first.fy)));
  DrawWindow(&frame, face.x, face.y, env::kCcsTargetZoom, kBlue, 1);
  std::vector<cv::Point> path;
  for (const EpisodeStep& s : r.steps) path.emplace_back(s.state.cx, s.state.cy);
  cv::polylines(frame, path, false, kYellow, 1, cv::LINE_AA);
  DrawWindow(&frame, first.cx, first.cy, first.z, kRed, 2);
  DrawWindow(&frame, last.cx, last.cy, last.z, kGreen, 2);
  DrawCross(&frame, face, kMagenta);
  PutLines(&frame, {"red: start window  green: final window", "yellow: window centre path",
                    "blue: target (face centre, z 96)  +: face"},
           cv::Point(2, 2), 16, 0.45);
  return frame;
}

cv::Size VideoFrameSize(env::EnvKind kind) {
  if (kind == env::EnvKind::kDcs) return cv::Size(kDcsVideoSide, kDcsVideoSide + kVideoCaptionHeight);
  return cv::Size(2 * env::kCcsFrameSide, env::kCcsFrameSide + kVideoCaptionHeight);
}

cv::Mat DrawVideoFrame(const EpisodeRecord& r, int t) {
  CAMRL_CHECK(t >= 0 && t < static_cast<int>(r.steps.size()));
  const EpisodeStep& step = r.steps[t];
  const env::EnvState& s = step.state;
  const cv::Size size = VideoFrameSize(r.kind);
  cv::Mat out(size, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<std::string> lines;
  const std::string action = step.has_action ? ActionLabel(r.kind, step.action) : "final state";
  lines.push_back("person " + std::to_string(r.person) + " series " + std::to_string(r.series) +
                  "  step " + std::to_string(t) + "/" + std::to_string(r.steps.size() - 1) +
                  "  action " + action);
  if (r.kind == env::EnvKind::kDcs) {
    UpscaleObservation(step.observation.data(), kDcsVideoSide)
        .copyTo(out(cv::Rect(0, 0, kDcsVideoSide, kDcsVideoSide)));
    lines.push_back(Fmt("tilt %+.0f  pan %+.0f  error %.3f", s.tilt, s.pan, step.error));
  } else {
    cv::Mat frame = FrameMat(r.ccs_frame);
    DrawCross(&frame, cv::Point(static_cast<int>(std::lround(s.fx)), static_cast<int>(std::lround(s.fy))),
              kMagenta);
    DrawWindow(&frame, s.cx, s.cy, s.z, kGreen, 2);
    frame.copyTo(out(cv::Rect(0, 0, env::kCcsFrameSide, env::kCcsFrameSide)));
    UpscaleObservation(step.observation.data(), env::kCcsFrameSide)
        .copyTo(out(cv::Rect(env::kCcsFrameSide, 0, env::kCcsFrameSide, env::kCcsFrameSide)));
    lines.push_back(Fmt("window (%.0f, %.0f) z %.0f   position error %.0f px", s.cx, s.cy, s.z,
                        PositionError(s)) +
                    Fmt("  zoom error %.0f px  error %.3f", ZoomError(s), step.error));
  }
  cv::Mat band = CaptionBand(lines, size.width, 0.45);
  band(cv::Rect(0, 0, size.width, std::min(band.rows, kVideoCaptionHeight)))
      .copyTo(out(cv::Rect(0, size.height - kVideoCaptionHeight, size.width,
                           std::min(band.rows, kVideoCaptionHeight))));
  return out;
}

Status WriteEpisodeVideo(const EpisodeRecord& r, const std::string& path, const PictureOptions& o) {
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<VideoFile> video,
                         VideoFile::Create(path, o.video_fps, VideoFrameSize(r.kind)));
  for (int t = 0; t < static_cast<int>(r.steps.size()); ++t) {
    CAMRL_RETURN_IF_ERROR(video->Write(DrawVideoFrame(r, t)));
  }
  video->Close();
  return Status::Ok();
}

}  // namespace camrl::render
