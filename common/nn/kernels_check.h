// Checks a kernel table (kernels.h) against plain loops in double precision, on random
// shapes: sizes 1-130 with odd ones, every transpose pair, leading dimensions past the
// rows, alpha and beta of 0, 1 and others. Used by the unit test and by
// camrl_kernels_selftest, which runs one path on an emulated CPU.
#ifndef CAMRL_COMMON_NN_KERNELS_CHECK_H_
#define CAMRL_COMMON_NN_KERNELS_CHECK_H_

#include <cstdio>

#include "common/nn/kernels.h"

namespace camrl::nn::kernels {

// Runs `rounds` random cases per kernel from `seed`; prints one line per failing case to
// `log` (if not null). Returns the number of failing cases.
int CheckAgainstReference(const KernelTable& table, unsigned seed, int rounds, std::FILE* log);

}  // namespace camrl::nn::kernels

#endif  // CAMRL_COMMON_NN_KERNELS_CHECK_H_
