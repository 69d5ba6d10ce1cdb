#include "common/nn/params.h"

#include "common/nn/thread_pool.h"

#include "common/status.h"

namespace camrl::nn {

std::size_t ParamSet::Add(const std::string& name, const std::vector<int>& shape) {
  CAMRL_CHECK(Find(name) == nullptr);
  TensorInfo t;
  t.name = name;
  t.shape = shape;
  t.offset = values_.size();
  t.size = 1;
  for (int d : shape) t.size *= static_cast<std::size_t>(d);
  values_.resize(values_.size() + t.size, 0.f);
  grads_.resize(values_.size(), 0.f);
  tensors_.push_back(t);
  return t.offset;
}

void ParamSet::ZeroGrad() { std::fill(grads_.begin(), grads_.end(), 0.f); }

const TensorInfo* ParamSet::Find(const std::string& name) const {
  for (const TensorInfo& t : tensors_)
    if (t.name == name) return &t;
  return nullptr;
}

void PolyakUpdate(const FloatBuffer& source, float tau, FloatBuffer* target, ThreadPool* pool) {
  CAMRL_CHECK(source.size() == target->size());
  const float keep = 1.f - tau;
  float* t = target->data();
  const float* s = source.data();
  SplitRange(pool, source.size(), 16, 8192, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) t[i] = keep * t[i] + tau * s[i];
  });
}

std::uint64_t Fnv1a64(const void* data, std::size_t size, std::uint64_t seed) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = seed;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace camrl::nn
