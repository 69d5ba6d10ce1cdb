// Random-shift augmentation: pixel-exact shifts with edge replication, offsets within the
// pad, and batches that are a pure function of the seed.
#include "common/nn/augment.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "common/frame.h"

namespace camrl::nn {
namespace {

// Channel 0 holds the row, channel 1 the column, channel 2 the frame number: a shifted
// pixel says where it came from.
std::vector<std::uint8_t> CoordinateFrames(int n) {
  std::vector<std::uint8_t> f(std::size_t(n) * kFrameBytes);
  for (int i = 0; i < n; ++i)
    for (int y = 0; y < kFrameSide; ++y)
      for (int x = 0; x < kFrameSide; ++x) {
        std::uint8_t* p = f.data() + i * kFrameBytes + (y * kFrameSide + x) * 3;
        p[0] = static_cast<std::uint8_t>(y);
        p[1] = static_cast<std::uint8_t>(x);
        p[2] = static_cast<std::uint8_t>(i);
      }
  return f;
}

int Clamp63(int v) { return v < 0 ? 0 : v > 63 ? 63 : v; }

TEST(ShiftFrame, EveryPixelComesFromTheShiftedPositionWithEdgesReplicated) {
  const auto in = CoordinateFrames(1);
  std::vector<std::uint8_t> out(kFrameBytes);
  for (auto [dy, dx] : {std::pair{0, 0}, {2, -3}, {-4, 4}, {4, 0}, {0, -1}, {-16, 16}}) {
    ShiftFrame(in.data(), dy, dx, out.data());
    int wrong = 0;
    for (int y = 0; y < kFrameSide; ++y)
      for (int x = 0; x < kFrameSide; ++x) {
        const std::uint8_t* p = out.data() + (y * kFrameSide + x) * 3;
        wrong += p[0] != Clamp63(y + dy) || p[1] != Clamp63(x + dx) || p[2] != 0;
      }
    EXPECT_EQ(wrong, 0) << "shift (" << dy << ", " << dx << ")";
  }
  // Hand case at a corner: shifted by (+2, -3), output (63, 0) replicates source (63, 0)
  // and output (10, 10) shows source (12, 7).
  ShiftFrame(in.data(), 2, -3, out.data());
  EXPECT_EQ(out[(63 * 64 + 0) * 3 + 0], 63);
  EXPECT_EQ(out[(63 * 64 + 0) * 3 + 1], 0);
  EXPECT_EQ(out[(10 * 64 + 10) * 3 + 0], 12);
  EXPECT_EQ(out[(10 * 64 + 10) * 3 + 1], 7);
}

// The (dy, dx) frame i of `out` was shifted by, read back from its centre pixel.
std::pair<int, int> OffsetOf(const std::vector<std::uint8_t>& out, int i) {
  const std::uint8_t* p = out.data() + i * kFrameBytes + (32 * kFrameSide + 32) * 3;
  return {p[0] - 32, p[1] - 32};
}

TEST(RandomShiftFrames, OffsetsArePerFrameWithinThePadAndCoverIt) {
  const int n = 400, pad = 4;
  const auto in = CoordinateFrames(n);
  std::vector<std::uint8_t> out(in.size());
  Rng rng(5);
  RandomShiftFrames(in.data(), n, pad, &rng, out.data());
  std::set<int> dys, dxs;
  std::set<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i) {
    auto [dy, dx] = OffsetOf(out, i);
    EXPECT_GE(dy, -pad);
    EXPECT_LE(dy, pad);
    EXPECT_GE(dx, -pad);
    EXPECT_LE(dx, pad);
    EXPECT_EQ(out[i * kFrameBytes + 2], i % 256);  // frame i stays frame i
    dys.insert(dy);
    dxs.insert(dx);
    pairs.insert({dy, dx});
  }
  EXPECT_EQ(dys.size(), 9u);  // every offset in [-4, 4] occurs on each axis
  EXPECT_EQ(dxs.size(), 9u);
  EXPECT_GT(pairs.size(), 60u);  // and the two axes are drawn independently (81 pairs)
}

TEST(RandomShiftFrames, IsAPureFunctionOfTheSeed) {
  const auto in = CoordinateFrames(32);
  std::vector<std::uint8_t> a(in.size()), b(in.size()), c(in.size());
  Rng ra(AugmentSeed(1, 100)), rb(AugmentSeed(1, 100)), rc(AugmentSeed(1, 101));
  RandomShiftFrames(in.data(), 32, 4, &ra, a.data());
  RandomShiftFrames(in.data(), 32, 4, &rb, b.data());
  RandomShiftFrames(in.data(), 32, 4, &rc, c.data());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);  // the next update gets other offsets
  EXPECT_NE(AugmentSeed(1, 100), AugmentSeed(2, 100));
}

TEST(RandomShiftFrames, PadZeroCopies) {
  const auto in = CoordinateFrames(3);
  std::vector<std::uint8_t> out(in.size());
  Rng rng(1);
  RandomShiftFrames(in.data(), 3, 0, &rng, out.data());
  EXPECT_EQ(out, in);
}

}  // namespace
}  // namespace camrl::nn
