#include "replay/replay_table.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>

namespace camrl::replay {
namespace {

using transport::SampleBatch;
using transport::TrajectoryChunk;

// Frame of (chunk c, position f) is filled with a pattern identifying both, so a sample can
// be traced back to the exact frames it must show.
void FillFrame(std::uint8_t* p, std::uint32_t c, std::uint32_t f) {
  for (std::size_t i = 0; i < kFrameBytes; ++i) p[i] = static_cast<std::uint8_t>((c * 31 + f * 7 + i) & 0xff);
  std::memcpy(p, &c, 4);
  std::memcpy(p + 4, &f, 4);
}

TrajectoryChunk MakeChunk(std::uint32_t c, int n, std::uint32_t action_dim = 0) {
  TrajectoryChunk k;
  k.sequence = c;
  k.action_dim = action_dim;
  k.frames.resize((n + 1) * kFrameBytes);
  for (int f = 0; f <= n; ++f) FillFrame(k.frames.data() + f * kFrameBytes, c, f);
  for (int i = 0; i < n; ++i) {
    if (action_dim == 0) {
      k.actions.push_back(static_cast<std::int32_t>((c + i) % 5));
    } else {
      for (std::uint32_t d = 0; d < action_dim; ++d) k.continuous_actions.push_back(0.01f * d + 0.001f * i);
    }
    // reward encodes (chunk, step) so the sample's frames can be checked against it
    k.rewards.push_back(static_cast<float>(c * 1000 + i));
    k.errors.push_back(0.5f);
    k.terminals.push_back(i == n - 1 ? 1 : 0);
  }
  return k;
}

std::unique_ptr<ReplayTable> Make(std::uint32_t capacity, int k, std::uint32_t dim = 0) {
  ReplayTableOptions o;
  o.capacity = capacity;
  o.max_chunk_steps = k;
  o.action_dim = dim;
  auto t = ReplayTable::Create(o);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return std::move(t).value();
}

// Every sampled transition (reward = c*1000 + i) must show frame (c, i) -> (c, i + 1).
void ExpectConsistent(const SampleBatch& b) {
  for (std::uint32_t j = 0; j < b.batch_size; ++j) {
    const auto c = static_cast<std::uint32_t>(b.rewards[j]) / 1000, i = static_cast<std::uint32_t>(b.rewards[j]) % 1000;
    std::uint8_t want[kFrameBytes];
    FillFrame(want, c, i);
    ASSERT_EQ(std::memcmp(b.obs.data() + j * kFrameBytes, want, kFrameBytes), 0) << "obs of chunk " << c << " step " << i;
    FillFrame(want, c, i + 1);
    ASSERT_EQ(std::memcmp(b.next_obs.data() + j * kFrameBytes, want, kFrameBytes), 0) << "next of chunk " << c;
  }
}

TEST(ReplayTableTest, SampleReturnsInsertedTransitions) {
  auto t = Make(100, 10);
  ASSERT_TRUE(t->Insert(MakeChunk(3, 10)).ok());
  EXPECT_EQ(t->size(), 10u);
  SampleBatch b;
  ASSERT_TRUE(t->Sample(64, &b).ok());
  ExpectConsistent(b);
  for (std::uint32_t j = 0; j < 64; ++j) {
    const int i = static_cast<int>(b.rewards[j]) % 1000;
    EXPECT_EQ(b.actions[j], (3 + i) % 5);
    EXPECT_EQ(b.terminals[j], i == 9 ? 1 : 0);
  }
  EXPECT_EQ(b.replay_size, 10u);
  EXPECT_EQ(b.inserted_total, 10u);
}

TEST(ReplayTableTest, EmptyTableRefusesToSample) {
  auto t = Make(100, 10);
  SampleBatch b;
  EXPECT_EQ(t->Sample(1, &b).code(), StatusCode::kFailedPrecondition);
}

TEST(ReplayTableTest, StoresEachFrameOnce) {
  auto t = Make(1000, 10);
  for (std::uint32_t c = 0; c < 50; ++c) ASSERT_TRUE(t->Insert(MakeChunk(c, 10)).ok());
  // 500 transitions fit in ~1000 + 2*100 + 11 frames: far less than 2 frames per transition.
  EXPECT_LT(t->frame_capacity(), 2u * 1000u);
  EXPECT_EQ(t->size(), 500u);
}

TEST(ReplayTableTest, CapacityBoundsSizeAndEvictsOldestFirst) {
  auto t = Make(100, 10);
  for (std::uint32_t c = 0; c < 25; ++c) ASSERT_TRUE(t->Insert(MakeChunk(c, 10)).ok());
  EXPECT_EQ(t->size(), 100u);
  EXPECT_EQ(t->counters().evicted, 150u);
  SampleBatch b;
  ASSERT_TRUE(t->Sample(2000, &b).ok());
  std::set<std::uint32_t> chunks;
  for (float r : b.rewards) chunks.insert(static_cast<std::uint32_t>(r) / 1000);
  EXPECT_EQ(*chunks.begin(), 15u);   // only the newest 10 chunks remain
  EXPECT_EQ(*chunks.rbegin(), 24u);
  EXPECT_EQ(chunks.size(), 10u);
}

TEST(ReplayTableTest, EvictionKeepsFramesConsistent) {
  // Mixed chunk lengths, many wrap-arounds of both rings, including very short chunks that
  // exhaust the frame ring before the transition ring.
  auto t = Make(97, 10);
  SampleBatch b;
  for (std::uint32_t c = 0; c < 400; ++c) {
    const int n = 1 + static_cast<int>((c * 7) % 10);
    ASSERT_TRUE(t->Insert(MakeChunk(c, n)).ok());
    ASSERT_LE(t->size(), 97u);
    ASSERT_TRUE(t->Sample(64, &b).ok());
    ExpectConsistent(b);
  }
}

TEST(ReplayTableTest, ContinuousActionsRoundTrip) {
  auto t = Make(50, 5, 3);
  ASSERT_TRUE(t->Insert(MakeChunk(1, 5, 3)).ok());
  SampleBatch b;
  ASSERT_TRUE(t->Sample(20, &b).ok());
  ASSERT_EQ(b.continuous_actions.size(), 60u);
  for (std::uint32_t j = 0; j < 20; ++j) {
    const int i = static_cast<int>(b.rewards[j]) % 1000;
    for (int d = 0; d < 3; ++d) EXPECT_FLOAT_EQ(b.continuous_actions[j * 3 + d], 0.01f * d + 0.001f * i);
  }
}

TEST(ReplayTableTest, RejectsChunksThatDoNotFit) {
  auto t = Make(50, 5);
  EXPECT_FALSE(t->Insert(MakeChunk(1, 6)).ok());     // longer than K
  EXPECT_FALSE(t->Insert(MakeChunk(1, 3, 3)).ok());  // continuous into a discrete table
  auto bad = MakeChunk(1, 3);
  bad.frames.resize(bad.frames.size() - 1);
  EXPECT_FALSE(t->Insert(bad).ok());
  EXPECT_EQ(t->size(), 0u);
}

TEST(ReplayTableTest, SamplingIsUniformAndSeeded) {
  auto a = Make(50, 10), b = Make(50, 10);
  for (std::uint32_t c = 0; c < 5; ++c) {
    ASSERT_TRUE(a->Insert(MakeChunk(c, 10)).ok());
    ASSERT_TRUE(b->Insert(MakeChunk(c, 10)).ok());
  }
  SampleBatch x, y;
  ASSERT_TRUE(a->Sample(10000, &x).ok());
  ASSERT_TRUE(b->Sample(10000, &y).ok());
  EXPECT_EQ(x.rewards, y.rewards);  // same seed, same draws
  std::vector<int> hits(50, 0);
  for (float r : x.rewards) {
    const int c = static_cast<int>(r) / 1000, i = static_cast<int>(r) % 1000;
    ++hits[c * 10 + i];
  }
  for (int h : hits) EXPECT_NEAR(h, 200, 56);  // 10000 / 50, ~4 sigma
}

TEST(ReplayTableTest, RefusesBadOptions) {
  ReplayTableOptions o;
  o.capacity = 5;
  o.max_chunk_steps = 10;
  EXPECT_FALSE(ReplayTable::Create(o).ok());
  o.capacity = 0;
  EXPECT_FALSE(ReplayTable::Create(o).ok());
}

}  // namespace
}  // namespace camrl::replay

namespace camrl::replay {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/" + name + "-" + std::to_string(::getpid());
}

TEST(ReplayTableSnapshotTest, CanBeRestoredFromSnapshot) {
  auto a = Make(97, 10);
  for (std::uint32_t c = 0; c < 40; ++c) ASSERT_TRUE(a->Insert(MakeChunk(c, 1 + (c % 10))).ok());
  const std::string path = TempPath("snap");
  ASSERT_TRUE(a->SaveSnapshot(path).ok());
  auto b = Make(97, 10);
  Status s = b->RestoreSnapshot(path);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(b->size(), a->size());
  EXPECT_EQ(b->counters().inserted, a->counters().inserted);
  SampleBatch x, y;
  ASSERT_TRUE(a->Sample(200, &x).ok());
  ASSERT_TRUE(b->Sample(200, &y).ok());
  EXPECT_EQ(x.rewards, y.rewards);  // same transitions and the same RNG state
  EXPECT_EQ(x.obs, y.obs);
  ExpectConsistent(y);
  // Inserting after a restore keeps frames consistent too.
  for (std::uint32_t c = 40; c < 60; ++c) ASSERT_TRUE(b->Insert(MakeChunk(c, 7)).ok());
  ASSERT_TRUE(b->Sample(200, &y).ok());
  ExpectConsistent(y);
  std::remove(path.c_str());
}

TEST(ReplayTableSnapshotTest, RejectsCorruptTruncatedAndMismatchedSnapshots) {
  auto a = Make(50, 5);
  ASSERT_TRUE(a->Insert(MakeChunk(1, 5)).ok());
  const std::string path = TempPath("snap-bad");
  ASSERT_TRUE(a->SaveSnapshot(path).ok());
  auto other = Make(60, 5);
  Status s = other->RestoreSnapshot(path);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find("capacity 50"), std::string::npos) << s.message();
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  auto b = Make(50, 5);
  EXPECT_EQ(b->RestoreSnapshot(path).code(), StatusCode::kDataLoss);
  bytes[100] ^= 1;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  EXPECT_EQ(b->RestoreSnapshot(path).code(), StatusCode::kDataLoss);
  EXPECT_EQ(b->size(), 0u);  // unchanged on error
  EXPECT_EQ(b->RestoreSnapshot(path + ".missing").code(), StatusCode::kNotFound);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace camrl::replay
