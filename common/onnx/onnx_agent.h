// An exported agent (onnx_model.h) run by OpenCV's DNN module: the model file is imported
// with cv::dnn::readNetFromONNX and every forward pass is OpenCV's, so `camrl eval --agent
// onnx --model FILE` checks the exported graph with an inference engine camrl did not write.
// Only the metadata (env kind, action meaning) is read by camrl's own parser.
//
// Thread safety: one thread at a time (the cv::dnn::Net keeps its buffers).
#ifndef CAMRL_COMMON_ONNX_ONNX_AGENT_H_
#define CAMRL_COMMON_ONNX_ONNX_AGENT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/env/agent.h"
#include "common/onnx/onnx_model.h"
#include "common/status.h"

namespace camrl::onnx_model {

class OpenCvOnnxNet {
 public:
  // Reads the metadata, imports the graph and runs it once on a black frame to learn the
  // output width. Errors are one line naming the file: not a model (ReadOnnxModelInfo),
  // OpenCV cannot import or run it, or its output is not [N, k].
  static StatusOr<std::unique_ptr<OpenCvOnnxNet>> Load(const std::string& path);
  ~OpenCvOnnxNet();

  const OnnxModelInfo& info() const { return info_; }
  int outputs() const { return outputs_; }  // values per frame
  // `n` uint8 BGR HWC frames (kFrameBytes each) -> row-major [n x outputs()] in *out.
  Status Forward(const std::uint8_t* frames, int n, std::vector<float>* out);
  // The same from mean-subtracted float frames (nn::Observations::Tensors): the mean is
  // added back, since the graph subtracts it itself.
  Status ForwardTensors(const float* tensors, int n, std::vector<float>* out);

 private:
  OpenCvOnnxNet() = default;
  Status Run(int n, std::vector<float>* out);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  OnnxModelInfo info_;
  int outputs_ = 0;
};

// The greedy agent of an exported model for `kind`: argmax of "q_values" (ties -> lowest
// action, as the DQN agent) or the "action" vector. InvalidArgument when the model was
// exported for another env (metadata "env") or its outputs do not fit `kind`.
StatusOr<std::unique_ptr<env::Agent>> LoadOnnxAgent(const std::string& path, env::EnvKind kind);

}  // namespace camrl::onnx_model

#endif  // CAMRL_COMMON_ONNX_ONNX_AGENT_H_
