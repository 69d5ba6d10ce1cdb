#include "common/cpu/cpu_isa.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace camrl::cpu {
namespace {

constexpr const char* kNames[] = {"baseline", "avx2", "avx512"};

Isa BestSupported() {
  if (CpuSupports(Isa::kAvx512)) return Isa::kAvx512;
  if (CpuSupports(Isa::kAvx2)) return Isa::kAvx2;
  return Isa::kBaseline;
}

// The path CAMRL_ISA asks for, or the best one; `error` gets the refusal, if any.
Isa Resolve(char* error, std::size_t size) {
  error[0] = '\0';
  const char* want = std::getenv("CAMRL_ISA");
  if (want == nullptr || want[0] == '\0') return BestSupported();
  for (int i = 0; i < 3; ++i) {
    if (std::strcmp(want, kNames[i]) != 0) continue;
    const Isa isa = static_cast<Isa>(i);
    if (!CpuSupports(isa))
      std::snprintf(error, size,
                    "CAMRL_ISA=%s: this CPU lacks the instructions of that path (it runs: %s)",
                    want, IsaName(BestSupported()));
    return isa;
  }
  std::snprintf(error, size, "CAMRL_ISA=%s: unknown path (use baseline, avx2 or avx512)", want);
  return BestSupported();
}

}  // namespace

const char* IsaName(Isa isa) { return kNames[static_cast<int>(isa)]; }

bool CpuSupports(Isa isa) {
  __builtin_cpu_init();
  switch (isa) {
    case Isa::kBaseline: return true;
    case Isa::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::kAvx512:
      return CpuSupports(Isa::kAvx2) && __builtin_cpu_supports("avx512f") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl");
  }
  return false;
}

bool CpuHasAvx512Vbmi() {
  __builtin_cpu_init();
  return CpuSupports(Isa::kAvx512) && __builtin_cpu_supports("avx512vbmi");
}

const char* CheckIsaEnvironment() {
  static char error[160];
  Resolve(error, sizeof error);
  return error[0] == '\0' ? nullptr : error;
}

Isa ActiveIsa() {
  // A function-local static: resolved once, thread-safe.
  static const Isa active = [] {
    char error[160];
    const Isa isa = Resolve(error, sizeof error);
    if (error[0] != '\0') {
      std::fprintf(stderr, "camrl: %s\n", error);
      std::abort();
    }
    return isa;
  }();
  return active;
}

}  // namespace camrl::cpu
