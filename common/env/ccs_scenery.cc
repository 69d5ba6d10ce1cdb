#include "common/env/ccs_scenery.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "common/env/env.h"

namespace camrl::env {
namespace {

constexpr int kSide = kCcsFrameSide;

Status OutOfRange(const char* field, double value, double lo, double hi) {
  char msg[160];
  std::snprintf(msg, sizeof msg, "env.randomise.%s is %g; it must be in [%g, %g]", field, value, lo, hi);
  return InvalidArgumentError(msg);
}

cv::Scalar RandomColour(Rng* rng) {
  return cv::Scalar(rng->Uniform(0, 256), rng->Uniform(0, 256), rng->Uniform(0, 256));
}

}  // namespace

Status ValidateSceneryOptions(const SceneryOptions& o) {
  // NaN fails every comparison below, so it is refused too.
  if (!(o.background_prob >= 0 && o.background_prob <= 1)) {
    return OutOfRange("background_prob", o.background_prob, 0, 1);
  }
  if (o.face_width_min != 0 || o.face_width_max != 0) {
    if (!(o.face_width_min >= kMinFaceWidth && o.face_width_min <= kMaxFaceWidth)) {
      return OutOfRange("face_width_min", o.face_width_min, kMinFaceWidth, kMaxFaceWidth);
    }
    if (!(o.face_width_max >= o.face_width_min && o.face_width_max <= kMaxFaceWidth)) {
      return OutOfRange("face_width_max", o.face_width_max, o.face_width_min, kMaxFaceWidth);
    }
  }
  if (!(o.brightness >= 0 && o.brightness <= 100)) return OutOfRange("brightness", o.brightness, 0, 100);
  if (!(o.contrast >= 0 && o.contrast <= 0.9f)) return OutOfRange("contrast", o.contrast, 0, 0.9);
  if (!(o.colour >= 0 && o.colour <= 0.5f)) return OutOfRange("colour", o.colour, 0, 0.5);
  if (o.shake_px < 0 || o.shake_px > kMaxShakePx) return OutOfRange("shake_px", o.shake_px, 0, kMaxShakePx);
  return Status::Ok();
}

SceneryDraw DrawScenery(const SceneryOptions& o, const CcsImage& image, Rng* rng) {
  // Every draw is taken whether or not its option is on, so turning one option on does not
  // change what the others draw for a seed.
  SceneryDraw d;
  d.textured = rng->UniformReal(0, 1) < o.background_prob;
  d.texture_seed = rng->Next();
  const double width = rng->UniformReal(o.face_width_min, o.face_width_max);
  if (o.face_width_max > 0 && image.face_w > 0) d.face_scale = width / image.face_w;
  d.brightness = rng->UniformReal(-o.brightness, o.brightness);
  d.contrast = rng->UniformReal(1 - o.contrast, 1 + o.contrast);
  for (double& g : d.gain) g = rng->UniformReal(1 - o.colour, 1 + o.colour);
  d.shake_amplitude = rng->Uniform(0, o.shake_px + 1);
  return d;
}

void PaintProceduralBackdrop(std::uint64_t seed, int width, int height, std::uint8_t* canvas) {
  Rng rng(seed);
  cv::Mat out(height, width, CV_8UC3, canvas);
  switch (rng.Uniform(0, 3)) {
    case 0: {  // a two-colour linear gradient at a random angle
      const cv::Scalar a = RandomColour(&rng), b = RandomColour(&rng);
      const double angle = rng.UniformReal(0, 2 * M_PI), c = std::cos(angle), s = std::sin(angle);
      const double span = std::abs(c) * width + std::abs(s) * height;
      for (int y = 0; y < height; ++y) {
        cv::Vec3b* row = out.ptr<cv::Vec3b>(y);
        for (int x = 0; x < width; ++x) {
          const double t = std::clamp(((x - width / 2.0) * c + (y - height / 2.0) * s) / span + 0.5, 0.0, 1.0);
          for (int k = 0; k < 3; ++k) row[x][k] = cv::saturate_cast<std::uint8_t>(a[k] + t * (b[k] - a[k]));
        }
      }
      break;
    }
    case 1: {  // smooth colour noise: a coarse random grid resized up
      const int cells = rng.Uniform(3, 17);
      cv::Mat grid(cells, cells, CV_8UC3);
      for (int y = 0; y < cells; ++y)
        for (int x = 0; x < cells; ++x)
          for (int k = 0; k < 3; ++k) grid.at<cv::Vec3b>(y, x)[k] = static_cast<std::uint8_t>(rng.Uniform(0, 256));
      cv::resize(grid, out, out.size(), 0, 0, cv::INTER_CUBIC);
      break;
    }
    default: {  // clutter: a base colour under rectangles, ellipses and lines
      out.setTo(RandomColour(&rng));
      const int shapes = rng.Uniform(8, 40);
      for (int i = 0; i < shapes; ++i) {
        const cv::Point p(rng.Uniform(0, width), rng.Uniform(0, height));
        const cv::Scalar colour = RandomColour(&rng);
        const int a = rng.Uniform(8, std::max(9, width / 4)), b = rng.Uniform(8, std::max(9, height / 4));
        switch (rng.Uniform(0, 3)) {
          case 0: cv::rectangle(out, cv::Rect(p.x - a / 2, p.y - b / 2, a, b), colour, cv::FILLED); break;
          case 1: cv::ellipse(out, p, cv::Size(a / 2, b / 2), rng.Uniform(0, 180), 0, 360, colour, cv::FILLED); break;
          default:
            cv::line(out, p, cv::Point(rng.Uniform(0, width), rng.Uniform(0, height)), colour, rng.Uniform(1, 8));
        }
      }
      break;
    }
  }
  const double sigma = rng.UniformReal(0, 3);
  if (sigma > 0.3) cv::GaussianBlur(out, out, cv::Size(), sigma);
  // Fine grain, so no backdrop is flat at the agent's 64x64 resolution either: one uniform
  // offset per pixel on all three channels (a per-channel normal draw costs several times more).
  const int amplitude = rng.Uniform(0, 13);
  if (amplitude == 0) return;
  cv::Mat grain(out.size(), CV_8U);
  cv::RNG(rng.Next()).fill(grain, cv::RNG::UNIFORM, 0, 2 * amplitude + 1);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* g = grain.ptr<std::uint8_t>(y);
    std::uint8_t* row = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      const int d = g[x] - amplitude;
      for (int k = 0; k < 3; ++k) row[3 * x + k] = cv::saturate_cast<std::uint8_t>(row[3 * x + k] + d);
    }
  }
}

PlacedFace PasteScene(const CcsImage& image, double scale, double face_x, double face_y, bool feathered, int width,
                int height, std::uint8_t* canvas) {
  CAMRL_CHECK(scale > 0 && (!feathered || image.face_w > 0));
  const int side = data::kSceneSide;
  const cv::Mat scene(side, side, CV_8UC3, const_cast<std::uint8_t*>(image.scene.data()));
  const int scaled = std::max(1, static_cast<int>(std::lround(side * scale)));
  cv::Mat picture;
  if (scaled == side) {
    picture = scene;
  } else {
    cv::resize(scene, picture, cv::Size(scaled, scaled), 0, 0, scaled < side ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  const double s = static_cast<double>(scaled) / side;  // the scale the rounding left
  const int left = static_cast<int>(std::lround(face_x - s * image.face_cx));
  const int top = static_cast<int>(std::lround(face_y - s * image.face_cy));
  const PlacedFace placed{left + s * image.face_cx, top + s * image.face_cy, s * image.face_w, s * image.face_h};
  const cv::Rect on_canvas = cv::Rect(left, top, scaled, scaled) & cv::Rect(0, 0, width, height);
  if (on_canvas.empty()) return placed;
  cv::Mat out(height, width, CV_8UC3, canvas);
  const cv::Rect in_picture = on_canvas - cv::Point(left, top);
  if (!feathered) {
    picture(in_picture).copyTo(out(on_canvas));
    return placed;
  }
  // The feathered ellipse, computed per pixel (a blurred mask costs tens of ms for a large
  // face): alpha 1 inside, 0 outside, linear over a band of 0.3 face widths across the edge.
  const double fw = s * image.face_w, fh = s * (image.face_h > 0 ? image.face_h : image.face_w);
  const double a = 1.1 * fw, b = 1.4 * fh, band = 0.3 * fw;
  const double cx = left + s * image.face_cx, cy = top + s * image.face_cy;
  const cv::Rect reach = cv::Rect(static_cast<int>(std::floor(cx - a - band)), static_cast<int>(std::floor(cy - b - band)),
                                  static_cast<int>(std::ceil(2 * (a + band))) + 2,
                                  static_cast<int>(std::ceil(2 * (b + band))) + 2) &
                         on_canvas;
  for (int y = reach.y; y < reach.y + reach.height; ++y) {
    const cv::Vec3b* src = picture.ptr<cv::Vec3b>(y - top);
    cv::Vec3b* dst = out.ptr<cv::Vec3b>(y);
    const double ny = (y + 0.5 - cy) / b;
    for (int x = reach.x; x < reach.x + reach.width; ++x) {
      const double nx = (x + 0.5 - cx) / a;
      const double r = std::sqrt(nx * nx + ny * ny);
      // Distance past the edge in pixels, along the ray (a first-order approximation).
      const double outside = (r - 1) * std::min(a, b);
      const int alpha = static_cast<int>(std::lround(255 * std::clamp(0.5 - outside / band, 0.0, 1.0)));
      if (alpha == 0) continue;
      const cv::Vec3b& p = src[x - left];
      for (int k = 0; k < 3; ++k) dst[x][k] = static_cast<std::uint8_t>((p[k] * alpha + dst[x][k] * (255 - alpha) + 127) / 255);
    }
  }
  return placed;
}

void PaintScenery(const CcsImage& image, float face_x, float face_y, const SceneryDraw& d, std::uint8_t* frame) {
  if (d.textured) {
    PaintProceduralBackdrop(d.texture_seed, kSide, kSide, frame);
  } else {
    cv::Mat(kSide, kSide, CV_8UC3, frame)
        .setTo(cv::Scalar(image.background[0], image.background[1], image.background[2]));
  }
  PasteScene(image, d.face_scale, face_x, face_y, d.textured, kSide, kSide, frame);
  if (d.brightness == 0 && d.contrast == 1 && d.gain[0] == 1 && d.gain[1] == 1 && d.gain[2] == 1) return;
  std::uint8_t lut[3][256];
  for (int k = 0; k < 3; ++k)
    for (int v = 0; v < 256; ++v) {
      lut[k][v] = cv::saturate_cast<std::uint8_t>(d.gain[k] * ((v - 128) * d.contrast + 128) + d.brightness);
    }
  for (int i = 0; i < kSide * kSide; ++i)
    for (int k = 0; k < 3; ++k) frame[3 * i + k] = lut[k][frame[3 * i + k]];
}

}  // namespace camrl::env
