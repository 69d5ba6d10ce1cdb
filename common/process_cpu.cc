#include "common/process_cpu.h"

#include <sys/resource.h>

#include <chrono>
#include <utility>

namespace camrl {
namespace {

double Seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6; }

}  // namespace

CpuReading ReadProcessCpu() {
  CpuReading r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  rusage u{};
  r.cpu_s = getrusage(RUSAGE_SELF, &u) == 0 ? Seconds(u.ru_utime) + Seconds(u.ru_stime) : -1;
  return r;
}

double CpuPercentOfOneCore(const CpuReading& from, const CpuReading& to) {
  const double wall = to.wall_s - from.wall_s;
  if (from.cpu_s < 0 || to.cpu_s < 0 || wall <= 0) return -1;
  // The kernel splits CPU time into user and system from sampled ticks; a share below
  // zero would only be that rounding, never real.
  const double cpu = to.cpu_s - from.cpu_s;
  return cpu > 0 ? 100.0 * cpu / wall : 0.0;
}

ProcessCpuMeter::ProcessCpuMeter(ReadFn read) : read_(std::move(read)), last_(read_()) {}

double ProcessCpuMeter::Sample() {
  const CpuReading now = read_();
  const double percent = CpuPercentOfOneCore(last_, now);
  last_ = now;
  return percent;
}

}  // namespace camrl
