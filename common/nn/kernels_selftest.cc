// camrl_kernels_selftest: runs the kernels of this process's path (kernels.h) against the
// double-precision reference and says which path it took. Built for the x86-64 baseline
// (only the kernel units carry vector code), so tests can run it on emulated CPUs that
// lack AVX or AVX-512 (tests/isa_dispatch_test.cc).
#include <cstdio>
#include <cstring>

#include "common/cpu/cpu_isa.h"
#include "common/nn/kernels.h"
#include "common/nn/kernels_check.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf(
          "usage: camrl_kernels_selftest\n"
          "Checks the NN kernels of the path this CPU runs (or CAMRL_ISA=baseline|avx2|avx512\n"
          "names) against a double-precision reference; prints 'isa: NAME' and 'ok'.\n"
          "Exit 0 when every case passes, 1 when one fails, 2 when CAMRL_ISA is refused.\n");
      return 0;
    }
    std::fprintf(stderr, "camrl_kernels_selftest: unknown argument '%s' (see --help)\n", argv[i]);
    return 2;
  }
  if (const char* error = camrl::cpu::CheckIsaEnvironment()) {
    std::fprintf(stderr, "camrl_kernels_selftest: %s\n", error);
    return 2;
  }
  const camrl::nn::kernels::KernelTable& table = camrl::nn::kernels::Active();
  std::printf("isa: %s\n", table.isa);
  const int failures = camrl::nn::kernels::CheckAgainstReference(table, 1, 40, stdout);
  std::printf("%s\n", failures == 0 ? "ok" : "FAILED");
  return failures == 0 ? 0 : 1;
}
