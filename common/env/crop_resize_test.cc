#include "common/env/crop_resize.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "common/frame.h"

namespace camrl::env {
namespace {

// A noisy 512x512 frame (the hardest case for weight rounding), padded for read-ahead.
std::vector<std::uint8_t> NoisyFrame() {
  std::vector<std::uint8_t> f(512 * 512 * 3 + kCropResizeReadAhead);
  std::mt19937 rng(3);
  for (auto& v : f) v = static_cast<std::uint8_t>(rng());
  return f;
}

TEST(CropResizer, MatchesOpenCvBilinearForEveryZoom) {
  auto f = NoisyFrame();
  CropResizer resizer(64, 192);
  cv::Mat full(512, 512, CV_8UC3, f.data());
  std::vector<std::uint8_t> ours(kFrameBytes), scalar(kFrameBytes);
  std::vector<float> tensor(kFrameBytes);
  for (int z = 64; z <= 192; ++z) {
    const int x0 = 20 + (z * 7) % (512 - 2 * z - 40), y0 = 20 + (z * 13) % (512 - 2 * z - 40);
    const std::uint8_t* origin = f.data() + (y0 * 512 + x0) * 3;
    resizer.Run(origin, 512 * 3, 2 * z, ours.data(), tensor.data());
    resizer.RunScalar(origin, 512 * 3, 2 * z, scalar.data(), nullptr);
    cv::Mat expected;
    cv::resize(full(cv::Rect(x0, y0, 2 * z, 2 * z)), expected, cv::Size(64, 64), 0, 0, cv::INTER_LINEAR);
    int worst = 0, worst_scalar = 0;
    double sum = 0;
    for (std::size_t i = 0; i < kFrameBytes; ++i) {
      int d = std::abs(int(ours[i]) - int(expected.data[i]));
      worst = std::max(worst, d);
      sum += d;
      worst_scalar = std::max(worst_scalar, std::abs(int(scalar[i]) - int(expected.data[i])));
      ASSERT_FLOAT_EQ(tensor[i], ours[i] - kChannelMean[i % 3]) << "z=" << z << " i=" << i;
    }
    EXPECT_LE(worst, 3) << "z=" << z;
    EXPECT_LT(sum / kFrameBytes, 0.6) << "z=" << z;
    EXPECT_LE(worst_scalar, 2) << "z=" << z;
  }
}

TEST(CropResizer, WithoutTensorWritesOnlyTheFrame) {
  auto f = NoisyFrame();
  CropResizer resizer(64, 192);
  std::vector<std::uint8_t> a(kFrameBytes), b(kFrameBytes);
  std::vector<float> tensor(kFrameBytes);
  resizer.Run(f.data() + (100 * 512 + 90) * 3, 512 * 3, 200, a.data(), nullptr);
  resizer.Run(f.data() + (100 * 512 + 90) * 3, 512 * 3, 200, b.data(), tensor.data());
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace camrl::env
