#include "common/onnx/onnx_agent.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>

#include "common/frame.h"

namespace camrl::onnx_model {

struct OpenCvOnnxNet::Impl {
  cv::dnn::Net net;
  cv::Mat blob;  // [n, 64, 64, 3] float32, the graph input
};

namespace {

// OpenCV logs an import failure on stderr (several lines) before it throws; the caller
// reports the exception as one line instead.
class QuietOpenCvLog {
 public:
  QuietOpenCvLog() : previous_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCvLog() { cv::utils::logging::setLogLevel(previous_); }

 private:
  cv::utils::logging::LogLevel previous_;
};

// cv::Exception::what() spans lines (file, function); err is the message itself.
std::string OneLine(const cv::Exception& e) {
  std::string m = e.err;
  std::replace(m.begin(), m.end(), '\n', ' ');
  return m;
}

}  // namespace

StatusOr<std::unique_ptr<OpenCvOnnxNet>> OpenCvOnnxNet::Load(const std::string& path) {
  std::unique_ptr<OpenCvOnnxNet> net(new OpenCvOnnxNet());
  CAMRL_ASSIGN_OR_RETURN(net->info_, ReadOnnxModelInfo(path));
  const OnnxModelInfo& info = net->info_;
  const std::vector<std::int64_t> want = {kBatch, kFrameSide, kFrameSide, kFrameChannels};
  if (info.input_dims != want) {
    return InvalidArgumentError("model " + path + ": input '" + info.input +
                                "' is not [N, 64, 64, 3] frames (camrl export writes that layout)");
  }
  net->impl_ = std::make_unique<Impl>();
  try {
    QuietOpenCvLog quiet;
    net->impl_->net = cv::dnn::readNetFromONNX(path);
    net->impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net->impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    return InvalidArgumentError("model " + path + ": OpenCV DNN cannot import it: " + OneLine(e));
  }
  if (net->impl_->net.empty()) return InvalidArgumentError("model " + path + ": OpenCV DNN imported no layers");
  // A probe on one black frame: the importer accepts graphs it cannot run.
  const std::vector<std::uint8_t> black(kFrameBytes, 0);
  std::vector<float> out;
  Status probe = net->Forward(black.data(), 1, &out);
  if (!probe.ok()) return probe.WithContext("model " + path);
  return net;
}

OpenCvOnnxNet::~OpenCvOnnxNet() = default;

Status OpenCvOnnxNet::Forward(const std::uint8_t* frames, int n, std::vector<float>* out) {
  if (n < 1) return InvalidArgumentError("batch of " + std::to_string(n) + " frames");
  const int dims[4] = {n, kFrameSide, kFrameSide, kFrameChannels};
  impl_->blob.create(4, dims, CV_32F);
  float* b = impl_->blob.ptr<float>();
  const std::size_t total = std::size_t(n) * kFrameBytes;
  for (std::size_t i = 0; i < total; ++i) b[i] = static_cast<float>(frames[i]);
  return Run(n, out);
}

Status OpenCvOnnxNet::ForwardTensors(const float* tensors, int n, std::vector<float>* out) {
  if (n < 1) return InvalidArgumentError("batch of " + std::to_string(n) + " frames");
  const int dims[4] = {n, kFrameSide, kFrameSide, kFrameChannels};
  impl_->blob.create(4, dims, CV_32F);
  float* b = impl_->blob.ptr<float>();
  const std::size_t total = std::size_t(n) * kFrameBytes;
  for (std::size_t i = 0; i < total; ++i) b[i] = tensors[i] + kChannelMean[i % kFrameChannels];
  return Run(n, out);
}

Status OpenCvOnnxNet::Run(int n, std::vector<float>* out) {
  cv::Mat y;
  try {
    QuietOpenCvLog quiet;
    impl_->net.setInput(impl_->blob, info_.input);
    y = impl_->net.forward(info_.output);
  } catch (const cv::Exception& e) {
    return InvalidArgumentError("OpenCV DNN forward failed: " + OneLine(e));
  }
  if (y.type() != CV_32F || y.dims != 2 || y.size[0] != n || y.size[1] < 1 || !y.isContinuous()) {
    std::string shape;
    for (int d = 0; d < y.dims; ++d) shape += (d ? "x" : "") + std::to_string(y.size[d]);
    return InvalidArgumentError("output '" + info_.output + "' is " + shape + " for " + std::to_string(n) +
                                " frames, not [N, k] float");
  }
  if (outputs_ != 0 && y.size[1] != outputs_) {
    return InvalidArgumentError("output width changed from " + std::to_string(outputs_) + " to " +
                                std::to_string(y.size[1]));
  }
  outputs_ = y.size[1];
  out->assign(y.ptr<float>(), y.ptr<float>() + std::size_t(n) * outputs_);
  return Status::Ok();
}

namespace {

class OnnxAgent final : public env::Agent {
 public:
  explicit OnnxAgent(std::unique_ptr<OpenCvOnnxNet> net) : net_(std::move(net)) {}
  std::string name() const override { return "onnx"; }

  Status Act(const env::AgentInput& input, env::Action* actions) override {
    if (input.n < 0) return InvalidArgumentError("negative batch size");
    if (input.n == 0) return Status::Ok();
    if (input.kind != net_->info().kind) {
      return InvalidArgumentError("an ONNX model for " + std::string(env::EnvKindName(net_->info().kind)) +
                                  " cannot act in " + env::EnvKindName(input.kind));
    }
    if (input.frames != nullptr) {
      CAMRL_RETURN_IF_ERROR(net_->Forward(input.frames, input.n, &out_));
    } else if (input.tensors != nullptr) {
      CAMRL_RETURN_IF_ERROR(net_->ForwardTensors(input.tensors, input.n, &out_));
    } else {
      return InvalidArgumentError("the ONNX agent needs frames or tensors");
    }
    const int k = net_->outputs();
    for (int i = 0; i < input.n; ++i) {
      const float* row = out_.data() + std::size_t(i) * k;
      if (env::IsContinuous(input.kind)) {
        actions[i] = env::Action::Continuous(row[0], row[1], row[2]);
      } else {
        actions[i] = env::Action::Discrete(static_cast<int>(std::max_element(row, row + k) - row));
      }
    }
    return Status::Ok();
  }

 private:
  std::unique_ptr<OpenCvOnnxNet> net_;
  std::vector<float> out_;
};

}  // namespace

StatusOr<std::unique_ptr<env::Agent>> LoadOnnxAgent(const std::string& path, env::EnvKind kind) {
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<OpenCvOnnxNet> net, OpenCvOnnxNet::Load(path));
  const OnnxModelInfo& info = net->info();
  if (info.kind != kind) {
    return InvalidArgumentError("model " + path + " is an agent for env " + env::EnvKindName(info.kind) +
                                " (its metadata), not " + env::EnvKindName(kind) + "; give --env " +
                                env::EnvKindName(info.kind));
  }
  const bool continuous = env::IsContinuous(kind);
  const int need = continuous ? env::ContinuousActionDims(kind) : env::NumDiscreteActions(kind);
  const char* output = continuous ? kActionOutput : kQValuesOutput;
  if (info.output != output || net->outputs() != need) {
    return InvalidArgumentError("model " + path + ": output '" + info.output + "' has " +
                                std::to_string(net->outputs()) + " values per frame; env " +
                                env::EnvKindName(kind) + " needs '" + output + "' with " +
                                std::to_string(need));
  }
  return std::unique_ptr<env::Agent>(std::make_unique<OnnxAgent>(std::move(net)));
}

}  // namespace camrl::onnx_model
