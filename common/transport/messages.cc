#include "common/transport/messages.h"

namespace camrl::transport {

void SampleBatch::Resize(std::uint32_t batch, std::uint32_t dim) {
  batch_size = batch;
  action_dim = dim;
  obs.resize(std::size_t{batch} * kFrameBytes);
  next_obs.resize(std::size_t{batch} * kFrameBytes);
  actions.resize(dim == 0 ? batch : 0);
  continuous_actions.resize(std::size_t{batch} * dim);
  rewards.resize(batch);
  terminals.resize(batch);
}

double RoleStats::Get(const std::string& name, double fallback) const {
  for (const auto& [n, v] : values) {
    if (n == name) return v;
  }
  return fallback;
}

std::uint64_t Fnv1a64(const std::uint8_t* data, std::size_t size) {
  // Eight bytes per iteration would change the hash; keep the byte-wise definition but let
  // the compiler unroll it. ~1 GB/s, i.e. ~1 ms for a 1.2 MB weights payload.
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace camrl::transport
