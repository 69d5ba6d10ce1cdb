// ParamSet: every tensor of a network in ONE contiguous float array (and a parallel
// gradient array), addressed by offset. Optimizer steps, gradient-norm clipping, Polyak
// averaging and serialisation are then single loops over flat memory.
#ifndef CAMRL_COMMON_NN_PARAMS_H_
#define CAMRL_COMMON_NN_PARAMS_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/nn/tensor.h"

namespace camrl::nn {

struct TensorInfo {
  std::string name;            // e.g. "conv1/kernel"
  std::vector<int> shape;      // Keras order, e.g. kernel (kh, kw, cin, cout)
  std::size_t offset = 0;      // into ParamSet::values()
  std::size_t size = 0;        // product of shape
};

class ParamSet {
 public:
  // Registers a zero-initialised tensor and returns its offset. Offsets stay valid; raw
  // pointers from data() do not survive a later Add().
  std::size_t Add(const std::string& name, const std::vector<int>& shape);

  float* data(std::size_t offset) { return values_.data() + offset; }
  const float* data(std::size_t offset) const { return values_.data() + offset; }
  float* grad(std::size_t offset) { return grads_.data() + offset; }
  const float* grad(std::size_t offset) const { return grads_.data() + offset; }

  FloatBuffer& values() { return values_; }
  const FloatBuffer& values() const { return values_; }
  FloatBuffer& grads() { return grads_; }
  const FloatBuffer& grads() const { return grads_; }
  const std::vector<TensorInfo>& tensors() const { return tensors_; }
  std::size_t size() const { return values_.size(); }

  void ZeroGrad();
  // Finds a tensor by name; nullptr if absent.
  const TensorInfo* Find(const std::string& name) const;

 private:
  std::vector<TensorInfo> tensors_;
  FloatBuffer values_;
  FloatBuffer grads_;
};

class ThreadPool;

// target = tau * source + (1 - tau) * target, element by element, over two equally built
// sets; split over `pool` when given (the same result: each element is on its own).
void PolyakUpdate(const FloatBuffer& source, float tau, FloatBuffer* target,
                  ThreadPool* pool = nullptr);

// 64-bit FNV-1a of a string (architecture signatures, checksums).
std::uint64_t Fnv1a64(const void* data, std::size_t size, std::uint64_t seed = 0xcbf29ce484222325ULL);

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_PARAMS_H_
