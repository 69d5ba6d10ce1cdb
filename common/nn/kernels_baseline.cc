// The baseline path of kernels.h (flags: common/nn/CMakeLists.txt).
#define CAMRL_KERNELS_NS isa_baseline
#define CAMRL_KERNELS_ISA "baseline"
#include "common/nn/kernels_impl.h"
