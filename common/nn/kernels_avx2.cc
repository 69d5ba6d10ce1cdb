// The avx2 path of kernels.h (flags: common/nn/CMakeLists.txt).
#define CAMRL_KERNELS_NS isa_avx2
#define CAMRL_KERNELS_ISA "avx2"
#include "common/nn/kernels_impl.h"
