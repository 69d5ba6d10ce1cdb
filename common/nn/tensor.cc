#include "common/nn/tensor.h"

#include <sstream>

namespace camrl::nn {

float Rng::Uniform(float lo, float hi) {
  std::uniform_real_distribution<float> d(lo, hi);
  return d(engine_);
}

float Rng::Normal(float mean, float stddev) {
  std::normal_distribution<float> d(mean, stddev);
  return d(engine_);
}

std::string Rng::State() const {
  std::ostringstream os;
  os << engine_;
  return os.str();
}

bool Rng::Restore(const std::string& state) {
  std::istringstream is(state);
  std::mt19937_64 e;
  is >> e;
  if (is.fail()) return false;
  engine_ = e;
  return true;
}

}  // namespace camrl::nn
