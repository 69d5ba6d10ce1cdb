// Test helpers for the learner: configs, a batch of random transitions, and an in-process
// replay (a VecEnv with random actions feeding a small ring buffer) behind BatchSource, so
// the service loop runs without DDS.
#ifndef CAMRL_LEARNER_TEST_SUPPORT_H_
#define CAMRL_LEARNER_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/env/test_env_data.h"
#include "common/env/vec_env.h"
#include "learner/learner_service.h"

namespace camrl::learner::testing {

// A per-process path in the temp directory: camrl_<pid>_<name>.
inline std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("camrl_" + std::to_string(::getpid()) + "_" + name)).string();
}

// `text` plus a data directory (Validate requires one; the tests use in-memory data).
inline ExperimentConfig TestConfig(const std::string& text) {
  StatusOr<ExperimentConfig> c =
      config::ParseConfig("data { dir: \"in-memory\" } " + text, "test.pbtxt");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? *c : ExperimentConfig();
}

// A SampleBatch of `n` random transitions (frames random, actions in range).
inline transport::SampleBatch RandomBatch(int n, int action_dim, int num_actions, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  transport::SampleBatch b;
  b.Resize(n, action_dim);
  for (auto& v : b.obs) v = static_cast<std::uint8_t>(rng());
  for (auto& v : b.next_obs) v = static_cast<std::uint8_t>(rng());
  for (auto& a : b.actions) a = static_cast<std::int32_t>(rng() % std::max(1, num_actions));
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (auto& a : b.continuous_actions) a = u(rng);
  for (auto& r : b.rewards) r = u(rng);
  for (std::size_t i = 0; i < b.terminals.size(); ++i) b.terminals[i] = (i % 5 == 4);
  return b;
}

// In-process replay: every Next() steps `envs` environments with uniformly random actions
// (one env step per update, the paper's protocol with envs = 1), then samples a batch.
class LocalReplaySource final : public BatchSource {
 public:
  LocalReplaySource(env::EnvKind kind, std::shared_ptr<const env::EnvData> data, int batch,
                    std::uint64_t seed)
      : kind_(kind), batch_(batch), rng_(seed) {
    auto v = env::VecEnv::Create(kind, std::move(data), {}, 1, seed);
    EXPECT_TRUE(v.ok());
    vec_ = std::move(v).value();
    frame_.resize(kFrameBytes);
    vec_->Reset({frame_.data(), nullptr, nullptr});
  }

  Status Next(transport::SampleBatch* b, std::chrono::milliseconds, const std::atomic<bool>* cancel) override {
    if (cancel != nullptr && cancel->load()) return CancelledError("cancelled");
    // Warm up to one batch, then one env step per sample (samples-per-insert = batch).
    do Step(); while (static_cast<int>(obs_.size()) < batch_);
    const int dim = env::ContinuousActionDims(kind_);
    b->Resize(batch_, dim);
    b->replay_size = obs_.size();
    b->inserted_total = inserted_;
    for (int i = 0; i < batch_; ++i) {
      const std::size_t k = rng_() % obs_.size();
      std::copy(obs_[k].begin(), obs_[k].end(), b->obs.begin() + i * kFrameBytes);
      std::copy(next_[k].begin(), next_[k].end(), b->next_obs.begin() + i * kFrameBytes);
      if (dim == 0) b->actions[i] = actions_[k].discrete;
      for (int d = 0; d < dim; ++d) b->continuous_actions[i * dim + d] = actions_[k].continuous[d];
      b->rewards[i] = rewards_[k];
      b->terminals[i] = 0;  // episodes end by time limit only: bootstrap, as in the paper
    }
    ++served_;
    if (interrupt_after_ > 0 && served_ >= interrupt_after_ && interrupt_ != nullptr) interrupt_->store(true);
    return Status::Ok();
  }
  StatValues Counters() const override { return {{"wait_ns", 0.0}}; }

  // Sets *flag after `n` batches (simulates SIGTERM mid-run).
  void InterruptAfter(int n, std::atomic<bool>* flag) {
    interrupt_after_ = n;
    interrupt_ = flag;
  }
  int served() const { return served_; }

 private:
  void Step() {
    env::Action a;
    if (env::IsContinuous(kind_)) {
      std::uniform_real_distribution<float> u(-1.f, 1.f);
      a = env::Action::Continuous(u(rng_), u(rng_), u(rng_));
    } else {
      a = env::Action::Discrete(static_cast<int>(rng_() % env::NumDiscreteActions(kind_)));
    }
    std::vector<std::uint8_t> before = frame_;
    env::StepResult r;
    std::vector<std::uint8_t> final_frame(kFrameBytes);
    vec_->Step(&a, {frame_.data(), nullptr, nullptr}, {&r, nullptr, final_frame.data()});
    obs_.push_back(before);
    next_.push_back(r.done ? final_frame : frame_);
    actions_.push_back(a);
    rewards_.push_back(r.reward);
    ++inserted_;
  }

  env::EnvKind kind_;
  int batch_;
  std::mt19937_64 rng_;
  std::unique_ptr<env::VecEnv> vec_;
  std::vector<std::uint8_t> frame_;
  std::vector<std::vector<std::uint8_t>> obs_, next_;
  std::vector<env::Action> actions_;
  std::vector<float> rewards_;
  std::uint64_t inserted_ = 0;
  int served_ = 0;
  int interrupt_after_ = 0;
  std::atomic<bool>* interrupt_ = nullptr;
};

// Records what the service sends.
class RecordingLink final : public ServiceLink {
 public:
  Status PublishWeights(transport::Weights* w) override {
    versions.push_back(w->version);
    last_payload = w->payload;
    last_hash = w->architecture_hash;
    return Status::Ok();
  }
  Status PublishStats(const StatValues& v) override {
    last_stats = v;
    ++stats_published;
    return Status::Ok();
  }
  bool stop_requested() const override { return stop; }
  Status RequestStop(const std::string& reason) override {
    stop = true;
    stop_reason = reason;
    return Status::Ok();
  }

  std::vector<std::uint64_t> versions;
  std::vector<std::uint8_t> last_payload;
  std::uint64_t last_hash = 0;
  StatValues last_stats;
  int stats_published = 0;
  bool stop = false;
  std::string stop_reason;
};

}  // namespace camrl::learner::testing

#endif  // CAMRL_LEARNER_TEST_SUPPORT_H_
