#include "common/nn/augment.h"

#include <algorithm>
#include <cstring>

#include "common/frame.h"
#include "common/status.h"

namespace camrl::nn {

void ShiftFrame(const std::uint8_t* in, int dy, int dx, std::uint8_t* out) {
  constexpr int kSide = kFrameSide, kC = kFrameChannels, kRow = kSide * kC;
  CAMRL_CHECK(dy > -kSide && dy < kSide && dx > -kSide && dx < kSide);
  // Columns [x0, x1) of an output row read the source row contiguously (x + dx in range);
  // the columns left of x0 repeat source column 0, right of x1 column 63.
  const int x0 = std::max(0, -dx), x1 = std::min(kSide, kSide - dx);
  for (int y = 0; y < kSide; ++y) {
    const std::uint8_t* src = in + std::clamp(y + dy, 0, kSide - 1) * kRow;
    std::uint8_t* dst = out + y * kRow;
    for (int x = 0; x < x0; ++x) std::memcpy(dst + x * kC, src, kC);
    std::memcpy(dst + x0 * kC, src + (x0 + dx) * kC, std::size_t(x1 - x0) * kC);
    for (int x = x1; x < kSide; ++x) std::memcpy(dst + x * kC, src + (kSide - 1) * kC, kC);
  }
}

void RandomShiftFrames(const std::uint8_t* in, int n, int pad, Rng* rng, std::uint8_t* out) {
  CAMRL_CHECK(pad >= 0 && pad <= 16 && n >= 0);
  const std::uint64_t span = 2 * static_cast<std::uint64_t>(pad) + 1;
  for (int i = 0; i < n; ++i) {
    const int dy = static_cast<int>(rng->Next() % span) - pad;
    const int dx = static_cast<int>(rng->Next() % span) - pad;
    ShiftFrame(in + std::size_t(i) * kFrameBytes, dy, dx, out + std::size_t(i) * kFrameBytes);
  }
}

std::uint64_t AugmentSeed(std::uint64_t seed, std::int64_t step) {
  // splitmix64 of (seed, step): neighbouring steps get unrelated streams.
  std::uint64_t z = seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(step) +
                    0x6a09e667f3bcc909ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace camrl::nn
