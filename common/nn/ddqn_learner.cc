#include "common/nn/ddqn_learner.h"

#include <cmath>

#include "common/nn/losses.h"

namespace camrl::nn {

DdqnLearner::DdqnLearner(const DdqnOptions& options)
    : options_(options),
      online_(std::make_unique<QNetwork>(options.network, options.seed)),
      target_(std::make_unique<QNetwork>(options.network, options.seed)),
      optimizer_(options.optimizer, 0, online_->params().size()),
      rng_(options.seed ^ 0x9e3779b97f4a7c15ULL) {}

DdqnLearner::~DdqnLearner() = default;

void DdqnLearner::ComputeTargets(const DdqnBatch& batch, float* y) {
  const int n = batch.size;
  const Observations next = Observations::Frames(batch.next_obs, n);
  q_next_target_ = target_->Forward(next, Mode::kInference, nullptr);
  if (options_.double_q) q_next_online_ = online_->Forward(next, Mode::kInference, nullptr);
  const Matrix& chooser = options_.double_q ? q_next_online_ : q_next_target_;
  for (int i = 0; i < n; ++i) {
    Eigen::Index best;
    chooser.col(i).maxCoeff(&best);
    y[i] = batch.rewards[i] + batch.discounts[i] * q_next_target_(best, i);
  }
}

DdqnStats DdqnLearner::Update(const DdqnBatch& batch) {
  const int n = batch.size;
  const int a_count = options_.network.outputs;
  CAMRL_CHECK(n > 0 && batch.obs && batch.actions && batch.rewards && batch.next_obs &&
              batch.discounts);
  y_.resize(1, n);
  ComputeTargets(batch, y_.data());

  const Matrix& q = online_->Forward(Observations::Frames(batch.obs, n), Mode::kTrain, &rng_);
  DdqnStats stats;
  grad_.setZero(a_count, n);
  const float inv_n = 1.f / static_cast<float>(n);
  const float delta = options_.huber_delta;
  double loss = 0, mean_q = 0;
  for (int i = 0; i < n; ++i) {
    const int a = batch.actions[i];
    CAMRL_CHECK(a >= 0 && a < a_count);
    const float x = q(a, i) - y_(0, i);
    const float ax = std::fabs(x);
    loss += ax <= delta ? 0.5 * x * x : delta * (ax - 0.5 * delta);
    grad_(a, i) = std::fmax(-delta, std::fmin(delta, x)) * inv_n;
    mean_q += q.col(i).maxCoeff();
  }
  stats.loss = static_cast<float>(loss * inv_n);
  stats.mean_q = static_cast<float>(mean_q * inv_n);

  online_->params().ZeroGrad();
  online_->Backward(grad_);
  stats.grad_norm = optimizer_.Step(&online_->params(), online_->pool());
  target_->SoftUpdateFrom(*online_, options_.tau);
  ++step_;
  return stats;
}

void DdqnLearner::QValues(const Observations& obs, float* q) { online_->Predict(obs, q); }

LearnerState DdqnLearner::Snapshot() const {
  LearnerState s;
  s.algorithm = "ddqn";
  s.networks.push_back(CaptureWeights(*online_, "online"));
  s.networks.push_back(CaptureWeights(*target_, "target"));
  s.optimizers.push_back(optimizer_.Save());
  s.learner_step = step_;
  s.rng_state = rng_.State();
  return s;
}

Status DdqnLearner::Restore(const LearnerState& state) {
  CAMRL_RETURN_IF_ERROR(CheckLearnerState(state, "ddqn", 2, 1));
  // Validate everything on scratch copies first, so a failure leaves the learner unchanged.
  QNetwork online(options_.network, 0), target(options_.network, 0);
  CAMRL_RETURN_IF_ERROR(ApplyWeights(state.networks[0], &online).WithContext("online"));
  CAMRL_RETURN_IF_ERROR(ApplyWeights(state.networks[1], &target).WithContext("target"));
  Optimizer opt = optimizer_;
  if (!opt.Load(state.optimizers[0]))
    return InvalidArgumentError("optimizer state does not match " +
                                std::string(OptimizerKindName(options_.optimizer.kind)) +
                                " over " + std::to_string(online.params().size()) +
                                " parameters");
  Rng rng;
  if (!rng.Restore(state.rng_state)) return InvalidArgumentError("bad rng_state");
  online_->CopyFrom(online);
  target_->CopyFrom(target);
  optimizer_ = opt;
  rng_ = rng;
  step_ = state.learner_step;
  return Status::Ok();
}

}  // namespace camrl::nn
