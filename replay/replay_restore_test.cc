// Restoring a replay snapshot: the table, the caller's extra state and the
// rate limiter's counts come back, and a sampler that was blocked before the restore is
// served at once after it. Bounded waits: a hang fails the test instead of hanging it.
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <future>
#include <string>

#include "replay/chunk_ledger.h"
#include "replay/rate_limiter.h"
#include "replay/replay_table.h"

namespace camrl::replay {
namespace {

using std::chrono::milliseconds;
using transport::TrajectoryChunk;

TrajectoryChunk Chunk(std::uint64_t seq, int n, std::uint8_t fill) {
  TrajectoryChunk c;
  c.sequence = seq;
  c.frames.assign((n + 1) * kFrameBytes, fill);
  c.actions.assign(n, 1);
  c.rewards.assign(n, 0.25f);
  c.errors.assign(n, 0.5f);
  c.terminals.assign(n, 0);
  return c;
}

std::unique_ptr<ReplayTable> Table() {
  ReplayTableOptions o;
  o.capacity = 200;
  o.max_chunk_steps = 10;
  auto t = ReplayTable::Create(o);
  CAMRL_CHECK(t.ok());
  return std::move(*t);
}

std::unique_ptr<RateLimiter> Limiter() {
  RateLimiterOptions o;
  o.min_size_to_sample = 50;
  o.samples_per_insert = 4;
  o.error_buffer = 64;
  o.max_insert = 10;
  o.max_sample = 8;
  auto l = RateLimiter::Create(o);
  CAMRL_CHECK(l.ok());
  return std::move(*l);
}

std::string TempPath(const std::string& tag) {
  return ::testing::TempDir() + "/restore_" + tag + "_" + std::to_string(getpid()) + ".snap";
}

TEST(ReplayRestoreTest, ASamplerBlockedBeforeTheRestoreIsServedRightAfterIt) {
  const std::string path = TempPath("blocked");
  {
    auto t = Table();
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(t->Insert(Chunk(i, 10, static_cast<std::uint8_t>(i))).ok());
    ASSERT_TRUE(t->WriteSnapshotFile(path, t->EncodeSnapshot("ledger state")).ok());
  }
  // A restarted replay: empty table and limiter, and a learner already asking for a batch.
  auto table = Table();
  auto limiter = Limiter();
  std::future<Status> sampler = std::async(std::launch::async, [&] {
    for (int attempt = 0; attempt < 100; ++attempt) {  // at most ~10 s
      Status s = limiter->AwaitSample(8, milliseconds(100));
      if (s.code() != StatusCode::kDeadlineExceeded) return s;
    }
    return DeadlineExceededError("sampler never served");
  });
  ASSERT_EQ(sampler.wait_for(milliseconds(300)), std::future_status::timeout) << "sampled an empty replay";

  std::string extra;
  ASSERT_TRUE(table->RestoreSnapshot(path, &extra).ok());
  EXPECT_EQ(extra, "ledger state");
  EXPECT_EQ(table->size(), 100u);
  const auto c = table->counters();
  limiter->RestoreCounts(c.inserted, c.sampled);
  ASSERT_EQ(sampler.wait_for(std::chrono::seconds(10)), std::future_status::ready)
      << "the blocked sampler hangs after the restore";
  EXPECT_TRUE(sampler.get().ok());
  transport::SampleBatch batch;
  EXPECT_TRUE(table->Sample(8, &batch).ok());
  std::remove(path.c_str());
}

TEST(ReplayRestoreTest, RestoredCountsKeepTheSamplesPerInsertRatio) {
  const std::string path = TempPath("ratio");
  auto t = Table();
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(t->Insert(Chunk(i, 10, 1)).ok());
  transport::SampleBatch b;
  for (int i = 0; i < 33; ++i) ASSERT_TRUE(t->Sample(8, &b).ok());  // 264 sampled of 100 inserted
  ASSERT_TRUE(t->SaveSnapshot(path).ok());
  auto restored = Table();
  ASSERT_TRUE(restored->RestoreSnapshot(path).ok());
  EXPECT_EQ(restored->counters().inserted, 100u);
  EXPECT_EQ(restored->counters().sampled, 264u);
  // diff = 100 x 4 - 264 = 136 = the lower bound (4 x 50 - 64): the learner must wait for
  // inserts, exactly as before the restart, not be served from a fresh count.
  auto limiter = Limiter();
  limiter->RestoreCounts(restored->counters().inserted, restored->counters().sampled);
  EXPECT_FALSE(limiter->CanSample(8));
  limiter->RecordInsert(10);
  EXPECT_TRUE(limiter->CanSample(8));
  std::remove(path.c_str());
}

TEST(ReplayRestoreTest, ACorruptSnapshotIsRefusedAndLeavesTheTableUnchanged) {
  const std::string path = TempPath("corrupt");
  auto t = Table();
  ASSERT_TRUE(t->Insert(Chunk(0, 10, 3)).ok());
  ASSERT_TRUE(t->WriteSnapshotFile(path, t->EncodeSnapshot("x")).ok());
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x5a');
  }
  auto fresh = Table();
  ASSERT_TRUE(fresh->Insert(Chunk(0, 5, 9)).ok());
  std::string extra = "untouched";
  Status s = fresh->RestoreSnapshot(path, &extra);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s.ToString();
  EXPECT_NE(s.message().find(path), std::string::npos);
  EXPECT_EQ(fresh->size(), 5u);
  EXPECT_EQ(extra, "untouched");
  std::remove(path.c_str());
}

TEST(ReplayRestoreTest, TheLedgerTravelsInsideTheSnapshot) {
  const std::string path = TempPath("ledger");
  auto t = Table();
  ChunkLedger ledger;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(t->Insert(Chunk(i, 10, 1)).ok());
    ledger.Account(5, i, ChunkFate::kStored);
  }
  ASSERT_TRUE(t->WriteSnapshotFile(path, t->EncodeSnapshot(ledger.Serialize())).ok());
  auto back = Table();
  std::string extra;
  ASSERT_TRUE(back->RestoreSnapshot(path, &extra).ok());
  auto parsed = ChunkLedger::Parse(extra);
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->actors().at(5)[0].stored, 3u);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace camrl::replay
