#include "common/nn/kernels.h"

namespace camrl::nn {
namespace isa_baseline { extern const kernels::KernelTable kTable; }
namespace isa_avx2 { extern const kernels::KernelTable kTable; }
namespace isa_avx512 { extern const kernels::KernelTable kTable; }

namespace kernels {

const KernelTable* ForIsa(cpu::Isa isa) {
  if (!cpu::CpuSupports(isa)) return nullptr;
  switch (isa) {
    case cpu::Isa::kBaseline: return &isa_baseline::kTable;
    case cpu::Isa::kAvx2: return &isa_avx2::kTable;
    case cpu::Isa::kAvx512: return &isa_avx512::kTable;
  }
  return nullptr;
}

const KernelTable& Active() {
  // ActiveIsa() only returns a path the CPU runs (it aborts otherwise), so never null.
  static const KernelTable* const table = ForIsa(cpu::ActiveIsa());
  return *table;
}

}  // namespace kernels
}  // namespace camrl::nn
