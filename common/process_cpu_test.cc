#include "common/process_cpu.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace camrl {
namespace {

TEST(CpuPercent, IsCpuTimeOverWallTimeInPercentOfOneCore) {
  EXPECT_DOUBLE_EQ(CpuPercentOfOneCore({10, 100}, {11, 102}), 50);
  EXPECT_DOUBLE_EQ(CpuPercentOfOneCore({10, 100}, {13.6, 102}), 180);  // two threads
}

TEST(CpuPercent, IsUnknownWithoutWallTimeOrAFailedReading) {
  EXPECT_EQ(CpuPercentOfOneCore({10, 100}, {11, 100}), -1);
  EXPECT_EQ(CpuPercentOfOneCore({-1, 100}, {11, 102}), -1);
  EXPECT_EQ(CpuPercentOfOneCore({10, 100}, {-1, 102}), -1);
}

TEST(CpuPercent, NeverNegative) { EXPECT_EQ(CpuPercentOfOneCore({10, 100}, {9.999999, 101}), 0); }

TEST(ProcessCpuMeter, EachSampleCoversTheTimeSinceThePreviousOne) {
  std::vector<CpuReading> readings = {{1, 10}, {2, 12}, {2, 14}, {5, 15}};
  std::size_t next = 0;
  ProcessCpuMeter meter([&] { return readings[next++]; });  // construction reads {1, 10}
  EXPECT_DOUBLE_EQ(meter.Sample(), 50);   // 1 s of CPU in 2 s
  EXPECT_DOUBLE_EQ(meter.Sample(), 0);    // idle
  EXPECT_DOUBLE_EQ(meter.Sample(), 300);  // three cores' worth in 1 s
}

TEST(ProcessCpuMeter, SeesABusyThreadAndAnIdleProcess) {
  ProcessCpuMeter meter;
  std::atomic<bool> stop{false};
  std::thread spin([&] {
    volatile double x = 0;
    while (!stop.load()) x = x + 1;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop.store(true);
  spin.join();
  // One spinning thread is 100% of a core on an idle machine; on a loaded one it still gets
  // a fair share of its time.
  EXPECT_GT(meter.Sample(), 20);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LT(meter.Sample(), 20);
}

}  // namespace
}  // namespace camrl
