// Matrix aliases and the seedable random source shared by the NN code.
//
// Layout convention (used by every layer): a batch of activations is a column-major
// matrix with one ROW per channel/feature and one COLUMN per (sample, pixel). For images
// that is exactly NHWC memory (channels fastest, then x, then y, then sample), so the
// public input layout of common/frame.h (row, col, BGR per sample) needs no transpose, and
// a flattened 2x2x64 feature map is Keras' Flatten order (h, w, c).
#ifndef CAMRL_COMMON_NN_TENSOR_H_
#define CAMRL_COMMON_NN_TENSOR_H_

#include <Eigen/Dense>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace camrl::nn {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using MatrixMap = Eigen::Map<Matrix>;
using ConstMatrixMap = Eigen::Map<const Matrix>;
using VectorMap = Eigen::Map<Vector>;
using ConstVectorMap = Eigen::Map<const Vector>;

// Float storage aligned for the widest SIMD (64 bytes with AVX-512). Everything the
// engine reduces over lives in these: Eigen peels unaligned heads differently per address,
// so plain std::vector storage would make results depend on where malloc put them.
using FloatBuffer = std::vector<float, Eigen::aligned_allocator<float>>;

enum class Mode {
  kTrain,      // batch-norm batch statistics (and running-stat update), dropout active
  kInference,  // batch-norm running statistics, no dropout
};

// A seedable, checkpointable random source (std::mt19937_64 underneath).
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}
  std::uint64_t Next() { return engine_(); }
  float Uniform(float lo, float hi);  // [lo, hi)
  float Normal(float mean, float stddev);
  // The full engine state as text; Restore() of that text continues the same sequence.
  std::string State() const;
  // Returns false (state unchanged) if `state` is not a valid engine state.
  bool Restore(const std::string& state);
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_TENSOR_H_
