// The paper's networks (the paper's Table 1) and what they share.
//
// Trunk: conv 5x5/2,16 -> [BN] -> act -> maxpool 2 -> [dropout]      (15x15x16)
//        conv 3x3,32   -> [BN] -> act -> maxpool 2 -> [dropout]      (6x6x32)
//        conv 3x3,64   -> [BN] -> act -> maxpool 2 -> [dropout]      (2x2x64)
//        flatten -> FC 128 act
// QNetwork:    trunk -> FC 64 act -> FC n linear         (also the pose regressor, n = 2)
//              or, dueling: FC 64 act -> {FC 1 (V), FC n (A)}, Q = V + A - mean(A)
// ActorCritic: trunk -> actor  FC 64 act -> FC 3 tanh
//                    -> critic concat(trunk, action) -> FC 64 act -> FC 1 linear
//                    [-> critic 2, the same shape (twin critics, TD3; beyond the paper)]
//
// Input: n observations, either uint8 frames (common/frame.h layout; the mean subtraction
// is fused into the first convolution) or float tensors already mean-subtracted
// (FramesToTensor). Outputs are column-major [outputs x n] (one column per sample).
//
// A network object caches the activations of its last Forward for Backward, so it is NOT
// thread-safe, and the input of a training Forward must stay valid until its Backward.
#ifndef CAMRL_COMMON_NN_NETWORK_H_
#define CAMRL_COMMON_NN_NETWORK_H_

#include <cstdint>
#include <memory>
#include <string>

#include "common/nn/params.h"
#include "common/nn/tensor.h"

namespace camrl::nn {

enum class Activation { kElu, kRelu };  // paper: ELU; the authors' code: ReLU
enum class Regularization {             // paper Table 6 variants
  kNone,
  kDropout,           // dropout after each conv block
  kBatchNorm,         // batch norm after each conv (the paper's choice)
  kBatchNormDropout,  // both
};

const char* ActivationName(Activation a);          // "elu" | "relu"
const char* RegularizationName(Regularization r);  // "none" | "dropout" | "bn" | "bn_dropout"

struct TrunkOptions {
  Activation activation = Activation::kElu;                 // paper: ELU
  Regularization regularization = Regularization::kBatchNorm;  // paper: batch norm
  float dropout_rate = 0.2f;    // fraction dropped, when dropout is on
  float bn_momentum = 0.99f;    // running = momentum * running + (1 - momentum) * batch
  float bn_epsilon = 1e-3f;     // Keras default
  int threads = 1;              // threads of the whole pass (1: the caller's only; more share
                                // ThreadPool::Shared); changes only the float rounding
};

// Input of a forward pass: exactly one of frames / tensors is non-null.
struct Observations {
  const std::uint8_t* frames = nullptr;  // n * kFrameBytes uint8, HWC BGR
  const float* tensors = nullptr;        // n * kFrameBytes float, mean-subtracted
  int n = 0;
  static Observations Frames(const std::uint8_t* f, int n) { return {f, nullptr, n}; }
  static Observations Tensors(const float* t, int n) { return {nullptr, t, n}; }
};

class ThreadPool;  // thread_pool.h
class Trunk;  // conv blocks + FC 128 (network_trunk.h)
class Dense;  // fully connected layer (layers.h)

// What checkpoints and weight broadcasts need from any network.
class Network {
 public:
  virtual ~Network();
  // Human-readable architecture, e.g. "q_net(outputs=7,act=elu,reg=bn,in=64x64x3)". Two
  // networks with the same signature have identical parameter layouts.
  const std::string& signature() const { return signature_; }
  std::uint64_t signature_hash() const;
  ParamSet& params() { return params_; }    // trainable tensors (+ gradients)
  const ParamSet& params() const { return params_; }
  ParamSet& buffers() { return buffers_; }  // batch-norm running mean / variance
  const ParamSet& buffers() const { return buffers_; }
  // Copies parameters and buffers from a network with the same signature (CHECKed).
  void CopyFrom(const Network& other);
  // Polyak: this = tau * source + (1 - tau) * this, for parameters AND running statistics
  // (keras-rl's soft update averages every weight, the BN moving statistics included).
  void SoftUpdateFrom(const Network& source, float tau);
  // The workers of this network's passes (TrunkOptions::threads > 1), shared with every
  // network of that thread count in the process; null with one thread.
  ThreadPool* pool() const { return pool_.get(); }

 protected:
  // Sets pool_ from the thread count (before any layer is told of it).
  void UsePool(int threads);
  std::shared_ptr<ThreadPool> pool_;
  std::string signature_;
  ParamSet params_;
  ParamSet buffers_;
};

struct QNetworkOptions {
  int outputs = 7;  // actions: 5 for DCS, 7 for CCS; 2 for the pose regressor
  TrunkOptions trunk;
  // Dueling head (Wang et al. 2016; beyond the paper, off by default): the FC 64 output
  // feeds a value stream V (FC 1) and an advantage stream A (FC outputs), both linear, and
  // Q = V + A - mean_a(A). The signature gains ",head=dueling", so checkpoints of the two
  // head kinds never load into each other.
  bool dueling = false;
};

class QNetwork : public Network {
 public:
  // Glorot-uniform kernels, zero biases, BN gamma 1 / beta 0 / running (0, 1).
  QNetwork(const QNetworkOptions& options, std::uint64_t seed);
  ~QNetwork() override;

  // Returns [outputs x n]. `rng` is used by dropout in kTrain (may be null otherwise).
  const Matrix& Forward(const Observations& obs, Mode mode, Rng* rng);
  // Accumulates d(loss)/d(params) into params().grads() for the last Forward (kTrain or
  // kInference). d_out: [outputs x n].
  void Backward(const Matrix& d_out);
  // Inference-mode outputs, row-major [n x outputs] into `out` (actors, evaluation).
  void Predict(const Observations& obs, float* out);

  const QNetworkOptions& options() const { return options_; }
  const Trunk& trunk() const { return *trunk_; }  // internals, for tests

  // The plain-head network computing the same Q: V + A - mean(A) is linear in the FC 64
  // output, so it folds into one Q layer, W_q = W_A - mean_rows(W_A) + w_V (and the same
  // for the biases); trunk, FC 64 and batch-norm statistics are copied. Used for the weight
  // broadcast, so actors need no head option. REQUIRES (CHECKed): this is dueling, `plain`
  // is not, and both have the same outputs and trunk options.
  void FoldDuelingInto(QNetwork* plain) const;

 private:
  const Matrix& trunk_features() const;
  QNetworkOptions options_;
  std::unique_ptr<Trunk> trunk_;
  std::unique_ptr<Dense> fc1_, fc2_;   // fc2_: the Q layer, or the advantage stream
  std::unique_ptr<Dense> value_;       // dueling only: the value stream
  Matrix h1_, out_, d_h1_, d_trunk_;  // head caches
  Matrix v_, d_v_, d_a_, d_h1_v_;     // dueling caches
};

struct ActorCriticOptions {
  int action_dims = 3;               // CCS continuous: (dx, dy, dz) in [-1, 1]
  TrunkOptions trunk;
  float output_init_stddev = 1e-3f;  // N(0, 0.001) init of both last layers (the paper's)
  // Twin critics (TD3, Fujimoto et al. 2018; beyond the paper, off by default): a second
  // critic head of the same shape on the same trunk. The signature gains ",critic=twin",
  // so checkpoints of the two kinds never load into each other; the plain-critic network
  // with the same actor is what actors receive (FoldTwinInto).
  bool twin_critic = false;
};

// Actor and critic sharing the trunk. By default the trunk is trained by the critic's TD
// loss only and the actor's policy gradient updates the actor head only (the trunk features
// are an input to it), so each weight has one loss and one learning rate.
// DdpgOptions::actor_trains_trunk instead also steps the trunk on the policy gradient, with
// the actor's optimizer, as the authors' Keras model does (its actor's weights include the
// shared layers).
class ActorCritic : public Network {
 public:
  ActorCritic(const ActorCriticOptions& options, std::uint64_t seed);
  ~ActorCritic() override;

  // Inference-mode policy, row-major [n x action_dims] in [-1, 1].
  void Act(const Observations& obs, float* out);
  // Inference-mode critic Q(s, a); actions row-major [n x action_dims], out [n].
  void CriticValues(const Observations& obs, const float* actions, float* out);

  // ---- training pieces (DdpgLearner) ----
  // Trunk features [128 x n] of obs, cached for BackwardTrunk.
  const Matrix& ForwardTrunk(const Observations& obs, Mode mode, Rng* rng);
  // Actor head on features: [action_dims x n], cached for BackwardActor (which reads
  // `features` again: keep it alive and unchanged until then).
  const Matrix& ForwardActor(const Matrix& features);
  // Critic head `head` (0, or 1 when twin_critic) on (features, actions [action_dims x n]):
  // [1 x n], cached per head for BackwardCritic.
  const Matrix& ForwardCritic(const Matrix& features, const Matrix& actions, int head = 0);
  // Backprop d_q [1 x n] through critic head `head` of its last ForwardCritic. Accumulates
  // that head's gradients when accumulate_params, and returns d/d(features) and
  // d/d(actions) through *d_features / *d_actions (either may be null).
  void BackwardCritic(const Matrix& d_q, bool accumulate_params, Matrix* d_features,
                      Matrix* d_actions, int head = 0);
  // Backprop d_actions through the actor head (accumulates actor-head gradients only).
  // preact_penalty > 0 adds the gradient of preact_penalty * mean_batch |u|^2, u the
  // pre-tanh output of the last ForwardActor. d_features (may be null) receives
  // d/d(features) through the actor head.
  void BackwardActor(const Matrix& d_actions, float preact_penalty = 0.f,
                     Matrix* d_features = nullptr);
  // Backprop d_features through the trunk of the last ForwardTrunk.
  void BackwardTrunk(const Matrix& d_features);

  // Parameter ranges in params(): [0, trunk_end()) = trunk, [0, actor_begin()) = trunk +
  // critic head (critic optimizer), [actor_begin(), size) = actor head (actor optimizer).
  std::size_t trunk_end() const { return trunk_end_; }
  std::size_t actor_begin() const { return actor_begin_; }
  const ActorCriticOptions& options() const { return options_; }
  int critic_heads() const { return options_.twin_critic ? 2 : 1; }

  // Copies trunk, batch-norm statistics, critic head 0 and the actor into the plain-critic
  // network `plain`, which then acts and values exactly as this one's head 0. REQUIRES
  // (CHECKed): this is twin, `plain` is not, same action dims and trunk options.
  void FoldTwinInto(ActorCritic* plain) const;

 private:
  struct CriticHead {
    std::unique_ptr<Dense> fc1, fc2;
    Matrix in, h, q, d_h, d_in;  // caches of the last ForwardCritic / BackwardCritic
  };
  CriticHead& head(int i);
  ActorCriticOptions options_;
  std::unique_ptr<Trunk> trunk_;
  CriticHead critic_[2];
  std::unique_ptr<Dense> actor_fc1_, actor_fc2_;
  std::size_t trunk_end_ = 0;
  std::size_t actor_begin_ = 0;
  const Matrix* actor_in_ = nullptr;  // features of the last ForwardActor
  Matrix actor_h_, actor_pre_, actor_out_;
  Matrix d_actor_h_, d_actor_pre_;
};

}  // namespace camrl::nn

#endif  // CAMRL_COMMON_NN_NETWORK_H_
