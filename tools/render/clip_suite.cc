#include "tools/render/clip_suite.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "common/env/ccs_scenery.h"
#include "common/env/rng.h"
#include "tools/render/image_files.h"

namespace camrl::render {
namespace {

cv::Vec3d RandomColour(env::Rng* rng, int lo, int hi) {
  return cv::Vec3d(rng->Uniform(lo, hi), rng->Uniform(lo, hi), rng->Uniform(lo, hi));
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

const char* ClipBackdropName(ClipBackdrop b) {
  switch (b) {
    case ClipBackdrop::kGrey: return "grey";
    case ClipBackdrop::kChecker: return "checker";
    case ClipBackdrop::kStripes: return "stripes";
  }
  return "?";
}

std::vector<ClipSpec> StandardClipSuite(const env::EnvData& data, int frames, std::uint64_t seed) {
  // Paths stay where the CCS window can centre on the face at the target zoom (window centre
  // within [116, 396] of the 512 frame: video x in [218, 742], y in [8, 532]).
  struct Condition {
    ClipBackdrop backdrop;
    double width;
    ClipPath path;
    double x0, y0, x1, y1;
  };
  const Condition conditions[] = {
      {ClipBackdrop::kGrey, 57, ClipPath::kLine, 300, 160, 660, 400},
      {ClipBackdrop::kChecker, 100, ClipPath::kCircle, 480, 270, 150, 0.5},
      {ClipBackdrop::kStripes, 160, ClipPath::kLine, 680, 380, 290, 150},
      {ClipBackdrop::kGrey, 230, ClipPath::kCircle, 480, 270, 120, 2.5},
      {ClipBackdrop::kChecker, 40, ClipPath::kLine, 640, 140, 320, 420},
      {ClipBackdrop::kStripes, 75, ClipPath::kCircle, 480, 270, 140, 4.0},
  };
  env::Rng rng(seed);
  std::vector<ClipSpec> suite;
  const int subjects = static_cast<int>(data.subjects.size());
  for (int i = 0; i < 6 && subjects > 0; ++i) {
    const Condition& c = conditions[i];
    ClipSpec s;
    s.backdrop = c.backdrop;
    s.subject = i % subjects;
    s.pose = rng.Uniform(0, static_cast<int>(data.subjects[s.subject].ccs.size()));
    s.face_width = c.width;
    s.path = c.path;
    s.x0 = c.x0;
    s.y0 = c.y0;
    s.x1 = c.x1;
    s.y1 = c.y1;
    s.frames = frames;
    s.seed = rng.Next();
    const env::EnvSubject& subject = data.subjects[s.subject];
    char name[96];
    std::snprintf(name, sizeof name, "%d_p%02ds%d_%s_w%d_%s", i + 1, subject.person, subject.series,
                  ClipBackdropName(c.backdrop), static_cast<int>(c.width), c.path == ClipPath::kLine ? "line" : "circle");
    s.name = name;
    suite.push_back(s);
  }
  return suite;
}

cv::Mat PaintClipBackdrop(const ClipSpec& spec) {
  env::Rng rng(spec.seed);
  cv::Mat out(kClipHeight, kClipWidth, CV_8UC3);
  switch (spec.backdrop) {
    case ClipBackdrop::kGrey: {
      const int v = rng.Uniform(100, 170);
      out.setTo(cv::Scalar(v, v, v));
      break;
    }
    case ClipBackdrop::kChecker: {
      const cv::Vec3d a = RandomColour(&rng, 40, 220), b = RandomColour(&rng, 40, 220);
      const int tile = rng.Uniform(24, 72);
      for (int y = 0; y < kClipHeight; ++y)
        for (int x = 0; x < kClipWidth; ++x) {
          const cv::Vec3d& c = ((x / tile + y / tile) % 2 == 0) ? a : b;
          out.at<cv::Vec3b>(y, x) = cv::Vec3b(c[0], c[1], c[2]);
        }
      break;
    }
    case ClipBackdrop::kStripes: {
      const cv::Vec3d a = RandomColour(&rng, 40, 220), b = RandomColour(&rng, 40, 220);
      const double px = rng.UniformReal(20, 60), py = rng.UniformReal(20, 60), phase = rng.UniformReal(0, 6.3);
      for (int y = 0; y < kClipHeight; ++y)
        for (int x = 0; x < kClipWidth; ++x) {
          const double t = 0.25 * (2 + std::sin(2 * M_PI * x / px + phase) + std::sin(2 * M_PI * y / py));
          const cv::Vec3d c = a + t * (b - a);
          out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(c[0]),
                                              cv::saturate_cast<std::uint8_t>(c[1]),
                                              cv::saturate_cast<std::uint8_t>(c[2]));
        }
      break;
    }
  }
  return out;
}

cv::Point2d ClipPathAt(const ClipSpec& spec, int frame) {
  const double t = spec.frames > 1 ? static_cast<double>(frame) / (spec.frames - 1) : 0;
  if (spec.path == ClipPath::kLine) {
    const double s = 0.5 * (1 - std::cos(M_PI * t));
    return {spec.x0 + s * (spec.x1 - spec.x0), spec.y0 + s * (spec.y1 - spec.y0)};
  }
  const double a = spec.y1 + 2 * M_PI * t;
  return {spec.x0 + spec.x1 * std::cos(a), spec.y0 + spec.x1 * std::sin(a)};
}

cv::Mat RenderClipFrame(const ClipSpec& spec, const env::CcsImage& image, const cv::Mat& backdrop, int frame,
                        FaceTruth* truth) {
  CAMRL_CHECK(image.face_w > 0 && backdrop.rows == kClipHeight && backdrop.cols == kClipWidth);
  cv::Mat out = backdrop.clone();
  const cv::Point2d at = ClipPathAt(spec, frame);
  const env::PlacedFace placed =
      env::PasteScene(image, spec.face_width / image.face_w, at.x, at.y, /*feathered=*/true, kClipWidth, kClipHeight,
                      out.data);
  if (truth != nullptr) *truth = FaceTruth{frame, placed.x, placed.y, placed.width};
  return out;
}

Status WriteClip(const ClipSpec& spec, const env::EnvData& data, const std::string& dir) {
  if (spec.subject < 0 || spec.subject >= static_cast<int>(data.subjects.size()) || spec.pose < 0 ||
      spec.pose >= static_cast<int>(data.subjects[spec.subject].ccs.size())) {
    return InvalidArgumentError("clip " + spec.name + ": no such subject or pose in the data");
  }
  const env::CcsImage& image = data.subjects[spec.subject].ccs[spec.pose];
  if (!(image.face_w > 0)) return FailedPreconditionError("clip " + spec.name + ": the picture has no face box");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return UnavailableError(dir + ": cannot create the clip directory (" + ec.message() + ")");
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<VideoFile> video,
                         VideoFile::Create(dir + "/clip.avi", 25, cv::Size(kClipWidth, kClipHeight)));
  std::ofstream csv(dir + "/truth.csv");
  if (!csv) return UnavailableError(dir + "/truth.csv: cannot create it");
  csv << "frame,face_x,face_y,face_width\n";
  const cv::Mat backdrop = PaintClipBackdrop(spec);
  char line[96];
  for (int f = 0; f < spec.frames; ++f) {
    FaceTruth t;
    CAMRL_RETURN_IF_ERROR(video->Write(RenderClipFrame(spec, image, backdrop, f, &t)));
    std::snprintf(line, sizeof line, "%d,%.3f,%.3f,%.3f\n", t.frame, t.x, t.y, t.width);
    csv << line;
  }
  video->Close();
  csv.flush();
  if (!csv) return UnavailableError(dir + "/truth.csv: write failed (disk full?)");
  return Status::Ok();
}

StatusOr<std::vector<FaceTruth>> ReadTruthCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot read the truth file");
  std::string line;
  if (!std::getline(in, line) || line.rfind("frame,face_x,face_y,face_width", 0) != 0) {
    return InvalidArgumentError(path + ": not a truth file (the first line must be frame,face_x,face_y,face_width)");
  }
  std::vector<FaceTruth> truth;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    FaceTruth t;
    char c1 = 0, c2 = 0, c3 = 0;
    std::istringstream s(line);
    if (!(s >> t.frame >> c1 >> t.x >> c2 >> t.y >> c3 >> t.width) || c1 != ',' || c2 != ',' || c3 != ',' ||
        !std::isfinite(t.x) || !std::isfinite(t.y) || !(t.width > 0) ||
        t.frame != static_cast<int>(truth.size())) {
      return InvalidArgumentError(path + ": line " + std::to_string(number) +
                                  " is not 'frame,face_x,face_y,face_width' with frames counting from 0 and a "
                                  "positive width");
    }
    truth.push_back(t);
  }
  if (truth.empty()) return InvalidArgumentError(path + ": no frames");
  return truth;
}

StatusOr<TrackScore> ScoreTrack(const std::vector<WindowAtFrame>& track, const std::vector<FaceTruth>& truth) {
  if (track.size() != truth.size() || track.empty()) {
    return InvalidArgumentError("the track has " + std::to_string(track.size()) + " frames and the truth " +
                                std::to_string(truth.size()));
  }
  std::vector<double> px, widths, zoom;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const double e = std::abs(track[i].video_cx - truth[i].x) + std::abs(track[i].video_cy - truth[i].y);
    px.push_back(e);
    widths.push_back(e / truth[i].width);
    zoom.push_back(std::abs(track[i].z - env::kCcsTargetZoom));
  }
  TrackScore s;
  s.frames = static_cast<int>(track.size());
  s.position_px = Median(px);
  s.position_widths = Median(widths);
  s.zoom_px = Median(zoom);
  return s;
}

}  // namespace camrl::render
