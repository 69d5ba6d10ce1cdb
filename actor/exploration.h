// Exploration schedules of the actors (the paper's) and the estimate of the GLOBAL
// environment step they are indexed by.
//
// The paper anneals epsilon from 1.0 to 0.1 over the first 95,000 environment steps of its
// single agent. With several actors the schedule runs on the steps of all actors together:
// each actor estimates that global count from the replay's inserted-transition counter
// (published on the stats topic about once a second) plus its own steps since, and falls
// back to its own steps x the number of actors while no replay stats have arrived.
#ifndef CAMRL_ACTOR_EXPLORATION_H_
#define CAMRL_ACTOR_EXPLORATION_H_

#include <cstdint>

namespace camrl::actor {

// Linear from `start` (t = 0) to `end` (t >= steps), then constant. steps == 0 gives `end`.
double LinearSchedule(double start, double end, std::uint64_t steps, std::uint64_t t);

// Ape-X fixed epsilon of actor i of n: base ^ (1 + alpha * i / (n - 1)); base when n == 1.
// REQUIRES: 0 <= i < n.
double ApexEpsilon(double base, double alpha, int i, int n);

// Ape-X-style fixed action-noise sigma of actor i of n (DDPG): log-spaced from `max`
// (i = 0) to `min` (i = n - 1); `max` when n == 1. min == 0 gives 0 for every i > 0.
// REQUIRES: 0 <= i < n, max > 0, 0 <= min.
double ApexNoise(double max, double min, int i, int n);

// The global step estimate. Not thread-safe (one per actor loop).
class GlobalStepEstimator {
 public:
  explicit GlobalStepEstimator(int num_actors) : num_actors_(num_actors < 1 ? 1 : num_actors) {}

  // The replay reported `inserted` transitions when this actor had taken `own_steps`.
  // Older (smaller) reports are ignored, so the estimate never goes backwards because of
  // a stale sample.
  void OnReplayInserted(std::uint64_t inserted, std::uint64_t own_steps);

  // The estimate when this actor has taken `own_steps`: the last replay report plus
  // num_actors x own steps since, or num_actors x own_steps without any report. Never
  // smaller than own_steps and never decreasing.
  std::uint64_t Estimate(std::uint64_t own_steps);

  bool has_replay_report() const { return has_report_; }

 private:
  int num_actors_;
  bool has_report_ = false;
  std::uint64_t replay_inserted_ = 0;
  std::uint64_t own_at_report_ = 0;
  std::uint64_t last_estimate_ = 0;
};

}  // namespace camrl::actor

#endif  // CAMRL_ACTOR_EXPLORATION_H_
