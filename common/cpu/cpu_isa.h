// Which instruction-set path the hot kernels run on (common/nn/kernels.h,
// common/env/crop_resize.h), chosen once per process.
//
// One binary carries three paths: x86-64 baseline (SSE2), AVX2 + FMA, and AVX-512
// (F, BW, DQ, VL + FMA). At the first use the best one the CPU has is taken, unless the
// environment variable CAMRL_ISA=baseline|avx2|avx512 names one; a name the CPU cannot run
// or does not know is refused by CheckIsaEnvironment() (which `camrl` calls before any
// command, so the user gets a one-line error) and aborts with that message in any other
// program that did not check first.
//
// This file and cpu_isa.cc are compiled for the x86-64 baseline in every build (no
// -march=native), so the choice itself runs on any x86-64 CPU.
#ifndef CAMRL_COMMON_CPU_CPU_ISA_H_
#define CAMRL_COMMON_CPU_CPU_ISA_H_

namespace camrl::cpu {

enum class Isa { kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };

// "baseline", "avx2", "avx512".
const char* IsaName(Isa isa);
// True when this CPU (and its OS) can run `isa`'s path.
bool CpuSupports(Isa isa);
// True when the CPU has AVX-512 VBMI (byte permutes), used by the CCS crop-resize on the
// AVX-512 path.
bool CpuHasAvx512Vbmi();

// The path of this process: CAMRL_ISA's, or the best CpuSupports() path. Stable for the
// life of the process; thread-safe.
Isa ActiveIsa();

// Null when CAMRL_ISA is unset or names a path this CPU runs; otherwise the message
// (which variable, what is wrong, what is allowed), in a static buffer. Plain C strings so
// that the kernels' libraries need nothing but this file to link against.
const char* CheckIsaEnvironment();

}  // namespace camrl::cpu

#endif  // CAMRL_COMMON_CPU_CPU_ISA_H_
