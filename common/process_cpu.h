// How much CPU this process uses: the figure every role publishes as "cpu_percent" (its
// stats, stats_channel.h), so `camrl monitor` and `camrl run` can show where the cores go.
#ifndef CAMRL_COMMON_PROCESS_CPU_H_
#define CAMRL_COMMON_PROCESS_CPU_H_

#include <functional>

namespace camrl {

// CPU time used by the whole process (all threads, user + system) and the steady clock,
// both in seconds, read together.
struct CpuReading {
  double cpu_s = 0;
  double wall_s = 0;
};

// The process's reading now: getrusage(RUSAGE_SELF) and std::chrono::steady_clock.
// cpu_s is negative when getrusage fails.
CpuReading ReadProcessCpu();

// Percent of one core used between two readings: 100 = one core busy the whole time, 180 =
// nearly two. -1 when either reading failed or no wall time passed between them.
double CpuPercentOfOneCore(const CpuReading& from, const CpuReading& to);

// The process's CPU use over successive intervals: each Sample() covers the time since the
// previous one (the first, since construction). Not thread-safe: one caller samples.
class ProcessCpuMeter {
 public:
  using ReadFn = std::function<CpuReading()>;
  // `read` is the seam for tests; by default the process's own reading.
  explicit ProcessCpuMeter(ReadFn read = ReadProcessCpu);

  // Percent of one core used since the previous Sample() (see CpuPercentOfOneCore).
  double Sample();

 private:
  ReadFn read_;
  CpuReading last_;
};

}  // namespace camrl

#endif  // CAMRL_COMMON_PROCESS_CPU_H_
