#include "common/nn/pose_regressor.h"

#include "common/nn/losses.h"

namespace camrl::nn {

namespace {
QNetworkOptions PoseNetOptions(const TrunkOptions& trunk) {
  QNetworkOptions o;
  o.outputs = 2;
  o.trunk = trunk;
  return o;
}
}  // namespace

PoseRegressor::PoseRegressor(const PoseRegressorOptions& options)
    : options_(options),
      net_(std::make_unique<QNetwork>(PoseNetOptions(options.trunk), options.seed)),
      optimizer_(options.optimizer, 0, net_->params().size()),
      rng_(options.seed ^ 0x9e3779b97f4a7c15ULL) {}

PoseRegressor::~PoseRegressor() = default;

float PoseRegressor::Step(const Observations& obs, const float* tilt_pan_deg) {
  target_ = ConstMatrixMap(tilt_pan_deg, 2, obs.n) / options_.degrees_scale;
  const Matrix& pred = net_->Forward(obs, Mode::kTrain, &rng_);
  const float loss = MseLoss(pred, target_, &grad_);
  net_->params().ZeroGrad();
  net_->Backward(grad_);
  optimizer_.Step(&net_->params(), net_->pool());
  ++step_;
  return loss;
}

void PoseRegressor::Predict(const Observations& obs, float* tilt_pan_deg) {
  net_->Predict(obs, tilt_pan_deg);
  for (int i = 0; i < 2 * obs.n; ++i) tilt_pan_deg[i] *= options_.degrees_scale;
}

LearnerState PoseRegressor::Snapshot() const {
  LearnerState s;
  s.algorithm = "pose";
  s.networks.push_back(CaptureWeights(*net_, "online"));
  s.optimizers.push_back(optimizer_.Save());
  s.learner_step = step_;
  s.rng_state = rng_.State();
  return s;
}

Status PoseRegressor::Restore(const LearnerState& state) {
  CAMRL_RETURN_IF_ERROR(CheckLearnerState(state, "pose", 1, 1));
  QNetwork net(net_->options(), 0);
  CAMRL_RETURN_IF_ERROR(ApplyWeights(state.networks[0], &net).WithContext("online"));
  Optimizer opt = optimizer_;
  if (!opt.Load(state.optimizers[0]))
    return InvalidArgumentError("optimizer state does not match this regressor");
  Rng rng;
  if (!rng.Restore(state.rng_state)) return InvalidArgumentError("bad rng_state");
  net_->CopyFrom(net);
  optimizer_ = opt;
  rng_ = rng;
  step_ = state.learner_step;
  return Status::Ok();
}

}  // namespace camrl::nn
