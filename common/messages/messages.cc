#include "common/messages/messages.h"

#include <cstring>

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
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t PayloadChecksum(const std::uint8_t* data, std::size_t size) {
  constexpr std::uint64_t kPrime = 1099511628211ull;
  std::uint64_t lane[4] = {14695981039346656037ull, 14695981039346656037ull ^ 1, 14695981039346656037ull ^ 2,
                           14695981039346656037ull ^ 3};
  std::size_t i = 0;
  for (; i + 32 <= size; i += 32) {
    for (int l = 0; l < 4; ++l) {
      std::uint64_t w;
      std::memcpy(&w, data + i + 8 * l, 8);
      lane[l] = (lane[l] ^ w) * kPrime;
    }
  }
  for (; i < size; ++i) lane[0] = (lane[0] ^ data[i]) * kPrime;
  std::uint64_t h = 14695981039346656037ull ^ size;
  for (int l = 0; l < 4; ++l) {
    for (int b = 0; b < 8; ++b) h = (h ^ ((lane[l] >> (8 * b)) & 0xff)) * kPrime;
  }
  return h;
}

}  // namespace camrl::transport
