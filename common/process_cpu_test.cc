#include "common/process_cpu.h"

#include <gtest/gtest.h>

#include <time.h>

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

double ProcessCpuClockS() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

double SteadyS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Against the kernel's other per-process clock, so the test holds on a loaded machine too,
// where a busy thread gets only part of a core.
TEST(ProcessCpuMeter, AgreesWithTheProcessCpuClockForABusyThread) {
  ProcessCpuMeter meter;
  const double cpu0 = ProcessCpuClockS(), wall0 = SteadyS();
  std::thread spin([] {
    const double until = ProcessCpuClockS() + 0.2;
    volatile double x = 0;
    while (ProcessCpuClockS() < until) x = x + 1;
  });
  spin.join();
  const double expected = 100 * (ProcessCpuClockS() - cpu0) / (SteadyS() - wall0);
  const double measured = meter.Sample();
  EXPECT_GT(expected, 1);
  EXPECT_NEAR(measured, expected, 0.15 * expected + 1);
}

TEST(ProcessCpuMeter, AnIdleProcessUsesAlmostNothing) {
  ProcessCpuMeter meter;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LT(meter.Sample(), 10);
}

}  // namespace
}  // namespace camrl
