// INTERNAL: taking samples on loan and converting them to plain structs.
#ifndef CAMRL_COMMON_TRANSPORT_TAKE_H_
#define CAMRL_COMMON_TRANSPORT_TAKE_H_

#include <algorithm>
#include <vector>

#include "common/transport/dds_entity.h"

namespace camrl::transport {

// Takes up to `max` (<= 16) samples from `reader` on loan, calls convert(wire, &plain) for
// each valid one, returns the loan and appends the plain structs to *out. Returns the
// number of samples taken (valid or not), or a negative DDS return code.
template <typename Wire, typename Plain, typename Convert>
int TakeInto(dds_entity_t reader, int max, Convert convert, std::vector<Plain>* out) {
  constexpr int kMax = 16;
  void* samples[kMax] = {};
  dds_sample_info_t infos[kMax];
  max = std::clamp(max, 1, kMax);
  const int n = dds_take(reader, samples, infos, static_cast<size_t>(max), static_cast<uint32_t>(max));
  if (n <= 0) return n;
  for (int i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    out->emplace_back();
    convert(*static_cast<const Wire*>(samples[i]), &out->back());
  }
  dds_return_loan(reader, samples, n);
  return n;
}

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_TAKE_H_
