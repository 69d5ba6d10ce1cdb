// The observation every simulator produces and every network consumes.
//
// A frame is 64x64 pixels, 3 channels, uint8, row-major HWC in OpenCV's BGR order: this
// is what travels over DDS and what the replay stores (12,288 bytes). A network input is
// the same layout as float with the paper's per-channel mean [109, 114, 131] (B, G, R)
// subtracted (the paper's data preparation).
#ifndef CAMRL_COMMON_FRAME_H_
#define CAMRL_COMMON_FRAME_H_

#include <cstddef>
#include <cstdint>

namespace camrl {

constexpr int kFrameSide = 64;
constexpr int kFrameChannels = 3;
constexpr int kFramePixels = kFrameSide * kFrameSide;
constexpr std::size_t kFrameBytes = std::size_t{kFramePixels} * kFrameChannels;  // 12,288
constexpr float kChannelMean[kFrameChannels] = {109.f, 114.f, 131.f};            // B, G, R

// out[i] = frame[i] - mean[channel of i], for one frame (kFrameBytes values).
inline void FrameToTensor(const std::uint8_t* frame, float* out) {
  for (int p = 0; p < kFramePixels; ++p) {
    out[3 * p + 0] = static_cast<float>(frame[3 * p + 0]) - kChannelMean[0];
    out[3 * p + 1] = static_cast<float>(frame[3 * p + 1]) - kChannelMean[1];
    out[3 * p + 2] = static_cast<float>(frame[3 * p + 2]) - kChannelMean[2];
  }
}

// The same for `n` consecutive frames.
inline void FramesToTensor(const std::uint8_t* frames, int n, float* out) {
  for (int i = 0; i < n; ++i) FrameToTensor(frames + i * kFrameBytes, out + i * kFrameBytes);
}

}  // namespace camrl

#endif  // CAMRL_COMMON_FRAME_H_
