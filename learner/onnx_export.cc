#include "learner/onnx_export.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "common/frame.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/trunk.h"
#include "learner/network_agents.h"

#ifndef CAMRL_VERSION
#define CAMRL_VERSION "unknown"
#endif

namespace camrl::learner {
namespace {

using onnx_model::kBatch;
using onnx_model::OnnxAttribute;
using onnx_model::OnnxModelBuilder;

// A tensor of a network's parameters or buffers, by name (present in every network of the
// signature the caller checked).
const float* Tensor(const nn::ParamSet& set, const std::string& name, std::size_t size) {
  const nn::TensorInfo* t = set.Find(name);
  CAMRL_CHECK(t != nullptr && t->size == size);
  return set.data(t->offset);
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

// Writes the graph shared by every network, from the input "frames" to the trunk features
// [N, 128], and returns the features' name.
class GraphWriter {
 public:
  GraphWriter(const nn::Network& net, const nn::TrunkOptions& trunk, OnnxModelBuilder* b)
      : net_(net), trunk_(trunk), b_(b) {}

  std::string Trunk() {
    b_->AddInput(onnx_model::kInputName, {kBatch, kFrameSide, kFrameSide, kFrameChannels});
    // The mean is subtracted in NHWC, broadcast along the last axis: OpenCV 4.6 imports a
    // [1,3,1,1] constant after the transpose as a layer that fails for a batch of 2.
    const std::string mean =
        b_->AddInitializer("mean_bgr", {kFrameChannels}, {kChannelMean[0], kChannelMean[1], kChannelMean[2]});
    std::string x = b_->AddNode("Sub", {onnx_model::kInputName, mean}, "frames_centred");
    x = b_->AddNode("Transpose", {x}, "input", {OnnxAttribute::Ints("perm", {0, 3, 1, 2})});
    // The geometry of trunk.cc: conv 5x5/2 16, conv 3x3 32, conv 3x3 64, each pooled 2x2.
    x = ConvBlock("conv1", x, kFrameChannels, 16, 5, 2);
    x = ConvBlock("conv2", x, 16, 32, 3, 1);
    x = ConvBlock("conv3", x, 32, 64, 3, 1);
    x = b_->AddNode("Flatten", {x}, "flat", {OnnxAttribute::Int("axis", 1)});
    // camrl flattens the 2x2x64 map as (h, w, c), ONNX's Flatten of NCHW as (c, h, w).
    std::vector<int> row_of(256);
    for (int c = 0; c < 64; ++c)
      for (int p = 0; p < 4; ++p) row_of[c * 4 + p] = p * 64 + c;
    return Activation(Dense("fc1", x, 256, nn::Trunk::kFeatures, &row_of), "fc1_act");
  }

  // Gemm of camrl's Dense `name` (kernel [in, out] row-major, Keras order) on x [N, in]:
  // B is written [out, in] with transB = 1. `row_of` maps the ONNX input index to camrl's.
  // `repeat` > 1 writes the layer's outputs that many times over (a one-unit layer as an
  // [N, repeat] tensor of equal columns).
  std::string Dense(const std::string& name, const std::string& x, int in, int out,
                    const std::vector<int>* row_of = nullptr, const std::string& output = "", int repeat = 1) {
    const float* w = Tensor(net_.params(), name + "/kernel", std::size_t(in) * out);
    const float* bias = Tensor(net_.params(), name + "/bias", std::size_t(out));
    const int rows = out * repeat;
    std::vector<float> bt(std::size_t(in) * rows), b(rows);
    for (int r = 0; r < rows; ++r) {
      const int o = r % out;
      b[r] = bias[o];
      for (int j = 0; j < in; ++j) {
        const int i = row_of != nullptr ? (*row_of)[j] : j;
        bt[std::size_t(r) * in + j] = w[std::size_t(i) * out + o];
      }
    }
    const std::string wn = b_->AddInitializer(name + "/W", {rows, in}, bt);
    const std::string bn = b_->AddInitializer(name + "/B", {rows}, b);
    return b_->AddNode("Gemm", {x, wn, bn}, output.empty() ? name : output, {OnnxAttribute::Int("transB", 1)});
  }

  std::string Activation(const std::string& x, const std::string& output) {
    if (trunk_.activation == nn::Activation::kElu) {
      return b_->AddNode("Elu", {x}, output, {OnnxAttribute::Float("alpha", 1.f)});
    }
    return b_->AddNode("Relu", {x}, output);
  }

 private:
  // conv -> [BN, folded] -> act -> maxpool 2x2. Kernel from camrl's HWIO to ONNX's OIHW.
  std::string ConvBlock(const std::string& name, const std::string& x, int cin, int cout, int k, int stride) {
    const std::size_t patch = std::size_t(k) * k * cin;
    const float* w = Tensor(net_.params(), name + "/kernel", patch * cout);
    const float* bias = Tensor(net_.params(), name + "/bias", std::size_t(cout));
    std::vector<double> scale(cout, 1.0), shift(cout, 0.0);
    const bool bn = trunk_.regularization == nn::Regularization::kBatchNorm ||
                    trunk_.regularization == nn::Regularization::kBatchNormDropout;
    if (bn) {  // inference batch norm: gamma * (y - mean) / sqrt(var + eps) + beta
      const float* gamma = Tensor(net_.params(), name + "_bn/gamma", std::size_t(cout));
      const float* beta = Tensor(net_.params(), name + "_bn/beta", std::size_t(cout));
      const float* mean = Tensor(net_.buffers(), name + "_bn/moving_mean", std::size_t(cout));
      const float* var = Tensor(net_.buffers(), name + "_bn/moving_variance", std::size_t(cout));
      for (int o = 0; o < cout; ++o) {
        scale[o] = double(gamma[o]) / std::sqrt(double(var[o]) + double(trunk_.bn_epsilon));
        shift[o] = double(beta[o]) - double(mean[o]) * scale[o];
      }
    }
    std::vector<float> oihw(patch * cout), b(cout);
    for (int o = 0; o < cout; ++o) {
      b[o] = static_cast<float>(scale[o] * bias[o] + shift[o]);
      for (int c = 0; c < cin; ++c)
        for (int ky = 0; ky < k; ++ky)
          for (int kx = 0; kx < k; ++kx) {
            const float v = w[((std::size_t(ky) * k + kx) * cin + c) * cout + o];
            oihw[((std::size_t(o) * cin + c) * k + ky) * k + kx] = static_cast<float>(scale[o] * v);
          }
    }
    const std::string wn = b_->AddInitializer(name + "/W", {cout, cin, k, k}, oihw);
    const std::string bn_name = b_->AddInitializer(name + "/B", {cout}, b);
    std::string y = b_->AddNode("Conv", {x, wn, bn_name}, name,
                                {OnnxAttribute::Ints("kernel_shape", {k, k}),
                                 OnnxAttribute::Ints("strides", {stride, stride})});
    y = Activation(y, name + "_act");
    return b_->AddNode("MaxPool", {y}, name + "_pool",
                       {OnnxAttribute::Ints("kernel_shape", {2, 2}), OnnxAttribute::Ints("strides", {2, 2})});
  }

  const nn::Network& net_;
  const nn::TrunkOptions& trunk_;
  OnnxModelBuilder* b_;
};

void SetNetworkMetadata(const nn::Network& net, const std::string& algorithm, env::EnvKind kind,
                        const std::string& output, OnnxModelBuilder* b) {
  b->SetProducerVersion(CAMRL_VERSION);
  b->SetMetadata(onnx_model::kMetaCamrlVersion, CAMRL_VERSION);
  b->SetMetadata(onnx_model::kMetaAlgorithm, algorithm);
  b->SetMetadata(onnx_model::kMetaSignature, net.signature());
  b->SetMetadata(onnx_model::kMetaEnv, env::EnvKindName(kind));
  b->SetMetadata(onnx_model::kMetaOutput, output);
  b->SetMetadata(onnx_model::kMetaActions, Join(onnx_model::ActionNames(kind)));
  b->SetMetadata(onnx_model::kMetaInputLayout,
                 "frames: float32 [N,64,64,3] NHWC, BGR, values 0..255 (the uint8 frame as float); "
                 "the graph subtracts input_mean and transposes to NCHW");
  char mean[64];
  std::snprintf(mean, sizeof mean, "%g,%g,%g", kChannelMean[0], kChannelMean[1], kChannelMean[2]);
  b->SetMetadata(onnx_model::kMetaInputMean, mean);
  b->SetDocString("camrl " + algorithm + " agent for " + env::EnvKindName(kind) + " (" + net.signature() +
                  "): " + (output == onnx_model::kQValuesOutput
                               ? "greedy action = argmax of q_values"
                               : "action = the deterministic actor's output in [-1, 1]"));
}

// The checkpoint's evaluation figures (learner_service.cc writes them into every
// checkpoint after an evaluation; best.ckpt's are the ones that selected it).
void AddEvalMetadata(const nn::LearnerState& state, env::EnvKind kind,
                     std::map<std::string, std::string>* meta) {
  auto get = [&](const char* key) -> const std::string* {
    auto it = state.extra.find(key);
    return it == state.extra.end() ? nullptr : &it->second;
  };
  const bool dcs = kind == env::EnvKind::kDcs;
  if (const std::string* u = get("last_eval_update")) {
    (*meta)["eval_split"] = "train";
    (*meta)["eval_update"] = *u;
    if (const std::string* a = get("last_eval_a")) (*meta)[dcs ? "eval_tilt_error_deg" : "eval_position_error_px"] = *a;
    if (const std::string* b = get("last_eval_b")) (*meta)[dcs ? "eval_pan_error_deg" : "eval_zoom_error_px"] = *b;
    if (const std::string* f = get("last_eval_final_error")) (*meta)["eval_final_error"] = *f;
  }
  if (const std::string* s = get("best_score")) (*meta)["best_score"] = *s;
  if (const std::string* u = get("best_update")) (*meta)["best_update"] = *u;
}

}  // namespace

StatusOr<env::EnvKind> EnvKindOfQNetwork(const nn::QNetwork& net) {
  for (env::EnvKind k : {env::EnvKind::kDcs, env::EnvKind::kCcs}) {
    if (env::NumDiscreteActions(k) == net.options().outputs) return k;
  }
  return InvalidArgumentError("network '" + net.signature() + "' has " + std::to_string(net.options().outputs) +
                              " outputs: no env has that many actions (dcs 5, ccs 7)");
}

StatusOr<env::EnvKind> EnvKindOfActor(const nn::ActorCritic& net) {
  if (net.options().action_dims == env::ContinuousActionDims(env::EnvKind::kCcsCont)) {
    return env::EnvKind::kCcsCont;
  }
  return InvalidArgumentError("network '" + net.signature() + "' has " +
                              std::to_string(net.options().action_dims) + " action dims; ccs-cont has 3");
}

StatusOr<std::unique_ptr<OnnxModelBuilder>> BuildQNetworkModel(const nn::QNetwork& net) {
  CAMRL_ASSIGN_OR_RETURN(env::EnvKind kind, EnvKindOfQNetwork(net));
  auto b = std::make_unique<OnnxModelBuilder>("camrl_q_network");
  GraphWriter g(net, net.options().trunk, b.get());
  const int n = net.options().outputs;
  std::string h = g.Activation(g.Dense("fc2", g.Trunk(), nn::Trunk::kFeatures, 64), "fc2_act");
  if (net.options().dueling) {
    // Q = V + (A - mean_a A), with every operand [N, n]: OpenCV 4.6 neither broadcasts two
    // computed tensors ([N, n] + [N, 1]) nor keeps ReduceMean's batch dimension free, so the
    // mean is a Gemm with the constant (1/n) matrix, and the value stream's single unit is
    // written n times over (W_V tiled), which gives V in every column.
    const std::string a = g.Dense("advantage", h, 64, n);
    const std::string mean_w =
        b->AddInitializer("advantage_mean/W", {n, n}, std::vector<float>(std::size_t(n) * n, 1.f / n));
    const std::string mean_b = b->AddInitializer("advantage_mean/B", {n}, std::vector<float>(n, 0.f));
    const std::string mean =
        b->AddNode("Gemm", {a, mean_w, mean_b}, "advantage_mean", {OnnxAttribute::Int("transB", 1)});
    const std::string centred = b->AddNode("Sub", {a, mean}, "advantage_centred");
    const std::string v = g.Dense("value", h, 64, 1, nullptr, "", /*repeat=*/n);
    b->AddNode("Add", {centred, v}, onnx_model::kQValuesOutput);
  } else {
    g.Dense("q", h, 64, n, nullptr, onnx_model::kQValuesOutput);
  }
  b->AddOutput(onnx_model::kQValuesOutput, {kBatch, n});
  SetNetworkMetadata(net, "ddqn", kind, onnx_model::kQValuesOutput, b.get());
  return b;
}

StatusOr<std::unique_ptr<OnnxModelBuilder>> BuildActorModel(const nn::ActorCritic& net) {
  CAMRL_ASSIGN_OR_RETURN(env::EnvKind kind, EnvKindOfActor(net));
  auto b = std::make_unique<OnnxModelBuilder>("camrl_actor");
  GraphWriter g(net, net.options().trunk, b.get());
  const int dims = net.options().action_dims;
  const std::string h = g.Activation(g.Dense("actor_fc", g.Trunk(), nn::Trunk::kFeatures, 64), "actor_fc_act");
  b->AddNode("Tanh", {g.Dense("actor_out", h, 64, dims)}, onnx_model::kActionOutput);
  b->AddOutput(onnx_model::kActionOutput, {kBatch, dims});
  SetNetworkMetadata(net, "ddpg", kind, onnx_model::kActionOutput, b.get());
  return b;
}

StatusOr<ExportSummary> ExportCheckpointToOnnx(const std::string& checkpoint, const std::string& network,
                                               const std::string& out) {
  CAMRL_ASSIGN_OR_RETURN(nn::LearnerState state, checkpoint::LoadCheckpointFile(checkpoint));
  if (state.algorithm != "ddqn" && state.algorithm != "ddpg") {
    return InvalidArgumentError(checkpoint + ": a '" + state.algorithm +
                                "' checkpoint has no greedy policy to export (camrl export takes ddqn and "
                                "ddpg learner checkpoints)");
  }
  CAMRL_ASSIGN_OR_RETURN(std::size_t index, SelectEvalNetwork(state, checkpoint, network));
  const nn::NetworkWeights& weights = state.networks[index];
  ExportSummary summary;
  summary.algorithm = state.algorithm;
  summary.role = weights.role;
  summary.signature = weights.signature;
  std::unique_ptr<OnnxModelBuilder> model;
  if (state.algorithm == "ddqn") {
    StatusOr<std::unique_ptr<nn::QNetwork>> net = QNetworkFromWeights(weights);
    if (!net.ok()) return net.status().WithContext(checkpoint);
    StatusOr<std::unique_ptr<OnnxModelBuilder>> m = BuildQNetworkModel(**net);
    if (!m.ok()) return m.status().WithContext(checkpoint);
    summary.kind = *EnvKindOfQNetwork(**net);
    summary.output = onnx_model::kQValuesOutput;
    model = std::move(m).value();
  } else {
    StatusOr<std::unique_ptr<nn::ActorCritic>> net = ActorCriticFromWeights(weights);
    if (!net.ok()) return net.status().WithContext(checkpoint);
    StatusOr<std::unique_ptr<OnnxModelBuilder>> m = BuildActorModel(**net);
    if (!m.ok()) return m.status().WithContext(checkpoint);
    summary.kind = env::EnvKind::kCcsCont;
    summary.output = onnx_model::kActionOutput;
    model = std::move(m).value();
  }
  std::map<std::string, std::string> meta;
  meta["network_role"] = weights.role;
  meta["learner_step"] = std::to_string(state.learner_step);
  meta["env_steps"] = std::to_string(state.env_steps);
  AddEvalMetadata(state, summary.kind, &meta);
  for (const auto& [k, v] : meta) model->SetMetadata(k, v);
  CAMRL_RETURN_IF_ERROR(model->WriteFile(out));
  summary.bytes = model->Serialize().size();
  StatusOr<onnx_model::OnnxModelInfo> written = onnx_model::ReadOnnxModelInfo(out);
  if (!written.ok()) return written.status().WithContext("reading back");
  summary.metadata = written->metadata;
  return summary;
}

}  // namespace camrl::learner
