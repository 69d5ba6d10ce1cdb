#include "common/nn/network.h"

#include <algorithm>
#include <cstring>

#include "common/nn/layers.h"
#include "common/nn/thread_pool.h"
#include "common/nn/trunk.h"
#include "common/status.h"

namespace camrl::nn {

const char* ActivationName(Activation a) { return a == Activation::kElu ? "elu" : "relu"; }

const char* RegularizationName(Regularization r) {
  switch (r) {
    case Regularization::kNone: return "none";
    case Regularization::kDropout: return "dropout";
    case Regularization::kBatchNorm: return "bn";
    case Regularization::kBatchNormDropout: return "bn_dropout";
  }
  return "?";
}

namespace {
// Only what changes the parameter layout goes into the signature (dropout rate, BN
// momentum do not: weights stay interchangeable).
std::string TrunkSignature(const TrunkOptions& t) {
  return std::string("act=") + ActivationName(t.activation) +
         ",reg=" + RegularizationName(t.regularization) + ",in=64x64x3";
}
}  // namespace

Network::~Network() = default;

std::uint64_t Network::signature_hash() const {
  return Fnv1a64(signature_.data(), signature_.size());
}

void Network::CopyFrom(const Network& other) {
  CAMRL_CHECK(other.signature_ == signature_);
  params_.values() = other.params_.values();
  buffers_.values() = other.buffers_.values();
}

void Network::SoftUpdateFrom(const Network& source, float tau) {
  CAMRL_CHECK(source.signature_ == signature_);
  PolyakUpdate(source.params_.values(), tau, &params_.values(), pool_.get());
  PolyakUpdate(source.buffers_.values(), tau, &buffers_.values(), pool_.get());
}

void Network::UsePool(int threads) {
  if (threads > 1) pool_ = ThreadPool::Shared(threads);
}

// ---------------- QNetwork ----------------

QNetwork::QNetwork(const QNetworkOptions& options, std::uint64_t seed) : options_(options) {
  CAMRL_CHECK(options.outputs > 0);
  // The plain head keeps its signature, tensor names and init order (old checkpoints load,
  // the paper's runs are unchanged); the dueling head appends to all three.
  signature_ = "q_net(outputs=" + std::to_string(options.outputs) + "," +
               TrunkSignature(options.trunk) + (options.dueling ? ",head=dueling" : "") + ")";
  trunk_ = std::make_unique<Trunk>(&params_, &buffers_, options.trunk);
  fc1_ = std::make_unique<Dense>(&params_, "fc2", Trunk::kFeatures, 64);
  fc2_ = std::make_unique<Dense>(&params_, options.dueling ? "advantage" : "q", 64,
                                 options.outputs);
  if (options.dueling) value_ = std::make_unique<Dense>(&params_, "value", 64, 1);
  UsePool(options.trunk.threads);
  for (Dense* d : {fc1_.get(), fc2_.get(), value_.get()})
    if (d != nullptr) d->set_pool(pool_.get());
  Rng rng(seed);
  trunk_->Init(&params_, &buffers_, &rng);
  fc1_->InitGlorot(&params_, &rng);
  fc2_->InitGlorot(&params_, &rng);
  if (value_) value_->InitGlorot(&params_, &rng);
}

QNetwork::~QNetwork() = default;

const Matrix& QNetwork::Forward(const Observations& obs, Mode mode, Rng* rng) {
  const Matrix& f = trunk_->Forward(&params_, &buffers_, obs, mode, rng);
  fc1_->Forward(params_, f, &h1_);
  ActivationForward(ToAct(options_.trunk.activation), &h1_);
  fc2_->Forward(params_, h1_, &out_);
  if (value_) {  // out_ holds A: Q = A + (V - mean A), per sample (column)
    value_->Forward(params_, h1_, &v_);
    const Eigen::RowVectorXf shift = v_.row(0) - out_.colwise().mean();
    out_.rowwise() += shift;
  }
  return out_;
}

void QNetwork::Backward(const Matrix& d_out) {
  if (value_) {
    // dQ_j/dV = 1, dQ_j/dA_k = [j == k] - 1/n: dV = sum_j dQ_j, dA = dQ - mean_j dQ_j.
    d_v_ = d_out.colwise().sum();
    d_a_ = d_out;
    const Eigen::RowVectorXf mean = d_out.colwise().mean();
    d_a_.rowwise() -= mean;
    fc2_->Backward(&params_, h1_, d_a_, &d_h1_);
    value_->Backward(&params_, h1_, d_v_, &d_h1_v_);
    d_h1_ += d_h1_v_;
  } else {
    fc2_->Backward(&params_, h1_, d_out, &d_h1_);
  }
  ActivationBackward(ToAct(options_.trunk.activation), h1_, &d_h1_);
  // Reads the trunk's cached features through fc1's input: the same matrix Forward used.
  fc1_->Backward(&params_, trunk_features(), d_h1_, &d_trunk_);
  trunk_->Backward(&params_, d_trunk_);
}

void QNetwork::Predict(const Observations& obs, float* out) {
  const Matrix& q = Forward(obs, Mode::kInference, nullptr);
  // [outputs x n] column-major == [n x outputs] row-major.
  std::memcpy(out, q.data(), sizeof(float) * q.size());
}

const Matrix& QNetwork::trunk_features() const { return trunk_->features(); }

void QNetwork::FoldDuelingInto(QNetwork* plain) const {
  const std::string& p = plain->signature_;
  CAMRL_CHECK(options_.dueling && !plain->options_.dueling &&
              p.substr(0, p.size() - 1) + ",head=dueling)" == signature_);
  // Everything but the Q layer has the same names, shapes and offsets in both networks.
  for (const TensorInfo& t : plain->params_.tensors()) {
    if (t.name == "q/kernel" || t.name == "q/bias") continue;
    const TensorInfo* src = params_.Find(t.name);
    CAMRL_CHECK(src != nullptr && src->size == t.size);
    std::copy(params_.data(src->offset), params_.data(src->offset) + t.size,
              plain->params_.data(t.offset));
  }
  plain->buffers_.values() = buffers_.values();
  const int n = options_.outputs, in = fc2_->in();
  const TensorInfo* a_w = params_.Find("advantage/kernel");
  const TensorInfo* a_b = params_.Find("advantage/bias");
  const TensorInfo* v_w = params_.Find("value/kernel");
  const TensorInfo* v_b = params_.Find("value/bias");
  const TensorInfo* q_w = plain->params_.Find("q/kernel");
  const TensorInfo* q_b = plain->params_.Find("q/bias");
  ConstMatrixMap aw(params_.data(a_w->offset), n, in);  // Dense layout: [out x in]
  ConstMatrixMap vw(params_.data(v_w->offset), 1, in);
  MatrixMap qw(plain->params_.data(q_w->offset), n, in);
  qw = aw;
  qw.rowwise() += vw.row(0) - aw.colwise().mean();
  ConstVectorMap ab(params_.data(a_b->offset), n);
  VectorMap qb(plain->params_.data(q_b->offset), n);
  qb = ab.array() + (params_.data(v_b->offset)[0] - ab.mean());
}

// ---------------- ActorCritic ----------------

ActorCritic::ActorCritic(const ActorCriticOptions& options, std::uint64_t seed)
    : options_(options) {
  CAMRL_CHECK(options.action_dims > 0);
  // The single-critic network keeps its signature, tensor names and init order (old
  // checkpoints load, the paper's runs are unchanged); the twin head appends to all three.
  signature_ = "actor_critic(actions=" + std::to_string(options.action_dims) + "," +
               TrunkSignature(options.trunk) + (options.twin_critic ? ",critic=twin" : "") + ")";
  trunk_ = std::make_unique<Trunk>(&params_, &buffers_, options.trunk);
  trunk_end_ = params_.size();
  const int critic_in = Trunk::kFeatures + options.action_dims;
  critic_[0].fc1 = std::make_unique<Dense>(&params_, "critic_fc", critic_in, 64);
  critic_[0].fc2 = std::make_unique<Dense>(&params_, "critic_q", 64, 1);
  if (options.twin_critic) {
    critic_[1].fc1 = std::make_unique<Dense>(&params_, "critic2_fc", critic_in, 64);
    critic_[1].fc2 = std::make_unique<Dense>(&params_, "critic2_q", 64, 1);
  }
  actor_begin_ = params_.size();
  actor_fc1_ = std::make_unique<Dense>(&params_, "actor_fc", Trunk::kFeatures, 64);
  actor_fc2_ = std::make_unique<Dense>(&params_, "actor_out", 64, options.action_dims);
  UsePool(options.trunk.threads);
  for (Dense* d : {critic_[0].fc1.get(), critic_[0].fc2.get(), critic_[1].fc1.get(),
                   critic_[1].fc2.get(), actor_fc1_.get(), actor_fc2_.get()})
    if (d != nullptr) d->set_pool(pool_.get());
  Rng rng(seed);
  trunk_->Init(&params_, &buffers_, &rng);
  critic_[0].fc1->InitGlorot(&params_, &rng);
  critic_[0].fc2->InitNormal(&params_, &rng, options.output_init_stddev);
  actor_fc1_->InitGlorot(&params_, &rng);
  actor_fc2_->InitNormal(&params_, &rng, options.output_init_stddev);
  if (options.twin_critic) {
    critic_[1].fc1->InitGlorot(&params_, &rng);
    critic_[1].fc2->InitNormal(&params_, &rng, options.output_init_stddev);
  }
}

ActorCritic::~ActorCritic() = default;

const Matrix& ActorCritic::ForwardTrunk(const Observations& obs, Mode mode, Rng* rng) {
  return trunk_->Forward(&params_, &buffers_, obs, mode, rng);
}

const Matrix& ActorCritic::ForwardActor(const Matrix& features) {
  actor_fc1_->Forward(params_, features, &actor_h_);
  ActivationForward(ToAct(options_.trunk.activation), &actor_h_);
  actor_fc2_->Forward(params_, actor_h_, &actor_pre_);
  actor_out_ = actor_pre_;
  ActivationForward(Act::kTanh, &actor_out_);
  actor_in_ = &features;
  return actor_out_;
}

ActorCritic::CriticHead& ActorCritic::head(int i) {
  CAMRL_CHECK(i >= 0 && i < critic_heads());
  return critic_[i];
}

const Matrix& ActorCritic::ForwardCritic(const Matrix& features, const Matrix& actions,
                                         int head_index) {
  CAMRL_CHECK(actions.rows() == options_.action_dims && actions.cols() == features.cols());
  CriticHead& c = head(head_index);
  c.in.resize(features.rows() + actions.rows(), features.cols());
  c.in.topRows(features.rows()) = features;
  c.in.bottomRows(actions.rows()) = actions;
  c.fc1->Forward(params_, c.in, &c.h);
  ActivationForward(ToAct(options_.trunk.activation), &c.h);
  c.fc2->Forward(params_, c.h, &c.q);
  return c.q;
}

void ActorCritic::BackwardCritic(const Matrix& d_q, bool accumulate_params, Matrix* d_features,
                                 Matrix* d_actions, int head_index) {
  CriticHead& c = head(head_index);
  c.fc2->Backward(&params_, c.h, d_q, &c.d_h, accumulate_params);
  ActivationBackward(ToAct(options_.trunk.activation), c.h, &c.d_h);
  c.fc1->Backward(&params_, c.in, c.d_h, &c.d_in, accumulate_params);
  const Eigen::Index f = Trunk::kFeatures;
  if (d_features != nullptr) *d_features = c.d_in.topRows(f);
  if (d_actions != nullptr) *d_actions = c.d_in.bottomRows(options_.action_dims);
}

void ActorCritic::FoldTwinInto(ActorCritic* plain) const {
  const std::string& p = plain->signature_;
  CAMRL_CHECK(options_.twin_critic && !plain->options_.twin_critic &&
              p.substr(0, p.size() - 1) + ",critic=twin)" == signature_);
  // Every tensor of the plain network has the same name and shape here (offsets differ:
  // the second critic sits before the actor).
  for (const TensorInfo& t : plain->params_.tensors()) {
    const TensorInfo* src = params_.Find(t.name);
    CAMRL_CHECK(src != nullptr && src->size == t.size);
    std::copy(params_.data(src->offset), params_.data(src->offset) + t.size,
              plain->params_.data(t.offset));
  }
  plain->buffers_.values() = buffers_.values();
}

void ActorCritic::BackwardActor(const Matrix& d_actions, float preact_penalty,
                                Matrix* d_features) {
  CAMRL_CHECK(actor_in_ != nullptr);
  d_actor_pre_ = d_actions;
  ActivationBackward(Act::kTanh, actor_out_, &d_actor_pre_);
  if (preact_penalty > 0.f) {
    d_actor_pre_ += (2.f * preact_penalty / static_cast<float>(actor_pre_.cols())) * actor_pre_;
  }
  actor_fc2_->Backward(&params_, actor_h_, d_actor_pre_, &d_actor_h_);
  ActivationBackward(ToAct(options_.trunk.activation), actor_h_, &d_actor_h_);
  actor_fc1_->Backward(&params_, *actor_in_, d_actor_h_, d_features);
}

void ActorCritic::BackwardTrunk(const Matrix& d_features) { trunk_->Backward(&params_, d_features); }

void ActorCritic::Act(const Observations& obs, float* out) {
  const Matrix& f = ForwardTrunk(obs, Mode::kInference, nullptr);
  const Matrix& a = ForwardActor(f);
  std::memcpy(out, a.data(), sizeof(float) * a.size());
}

void ActorCritic::CriticValues(const Observations& obs, const float* actions, float* out) {
  const Matrix& f = ForwardTrunk(obs, Mode::kInference, nullptr);
  Matrix a = ConstMatrixMap(actions, options_.action_dims, obs.n);
  const Matrix& q = ForwardCritic(f, a, 0);
  std::memcpy(out, q.data(), sizeof(float) * q.size());
}

}  // namespace camrl::nn
