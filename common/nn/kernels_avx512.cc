// The avx512 path of kernels.h (flags: common/nn/CMakeLists.txt).
#define CAMRL_KERNELS_NS isa_avx512
#define CAMRL_KERNELS_ISA "avx512"
#include "common/nn/kernels_impl.h"
