#include "actor/exploration.h"

#include <algorithm>
#include <cmath>

#include "common/status.h"

namespace camrl::actor {

double LinearSchedule(double start, double end, std::uint64_t steps, std::uint64_t t) {
  if (steps == 0 || t >= steps) return end;
  const double f = static_cast<double>(t) / static_cast<double>(steps);
  return start + (end - start) * f;
}

double ApexEpsilon(double base, double alpha, int i, int n) {
  CAMRL_CHECK(n >= 1 && i >= 0 && i < n);
  if (n == 1) return base;
  return std::pow(base, 1.0 + alpha * static_cast<double>(i) / static_cast<double>(n - 1));
}

double ApexNoise(double max, double min, int i, int n) {
  CAMRL_CHECK(n >= 1 && i >= 0 && i < n && max > 0 && min >= 0);
  if (n == 1 || i == 0) return max;
  return max * std::pow(min / max, static_cast<double>(i) / static_cast<double>(n - 1));
}

void GlobalStepEstimator::OnReplayInserted(std::uint64_t inserted, std::uint64_t own_steps) {
  if (has_report_ && inserted <= replay_inserted_) return;
  has_report_ = true;
  replay_inserted_ = inserted;
  own_at_report_ = own_steps;
}

std::uint64_t GlobalStepEstimator::Estimate(std::uint64_t own_steps) {
  std::uint64_t estimate;
  if (has_report_) {
    const std::uint64_t since = own_steps > own_at_report_ ? own_steps - own_at_report_ : 0;
    estimate = replay_inserted_ + since * static_cast<std::uint64_t>(num_actors_);
  } else {
    estimate = own_steps * static_cast<std::uint64_t>(num_actors_);
  }
  estimate = std::max({estimate, own_steps, last_estimate_});
  last_estimate_ = estimate;
  return estimate;
}

}  // namespace camrl::actor
