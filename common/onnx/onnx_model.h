// ONNX model files of exported camrl agents: building one (OnnxModelBuilder, used by
// `camrl export`) and reading back what it says about itself (ReadOnnxModelInfo, used by
// the ONNX agent and `camrl control --model`). The protobuf schema (idl/onnx.proto) stays
// inside this library: callers see names, shapes, floats and strings only.
//
// The contract of an exported agent (docs/DEPLOY.md, "Deploying an exported agent"):
//   input  "frames"   float32 [N, 64, 64, 3]: the uint8 BGR HWC frames as 0..255 values (NHWC);
//                     the graph subtracts the mean and transposes to NCHW itself
//   output "q_values" float32 [N, actions]  (DQN, dueling DQN; greedy action = argmax)
//       or "action"   float32 [N, 3]        (DDPG actor, after its tanh, in [-1, 1])
//   metadata_props    the keys below
#ifndef CAMRL_COMMON_ONNX_ONNX_MODEL_H_
#define CAMRL_COMMON_ONNX_ONNX_MODEL_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/env/env.h"
#include "common/status.h"

namespace camrl::onnx_model {

inline constexpr char kInputName[] = "frames";
inline constexpr char kQValuesOutput[] = "q_values";
inline constexpr char kActionOutput[] = "action";
// The operator set the exporter writes: old enough for OpenCV 4.6's ONNX importer, and
// every operator used keeps its opset-13 form in later sets as well.
inline constexpr std::int64_t kOpsetVersion = 13;
inline constexpr std::int64_t kIrVersion = 7;  // the IR version of opset 13 (ONNX 1.8)

// metadata_props keys (values are text).
inline constexpr char kMetaEnv[] = "env";                    // dcs | ccs | ccs-cont
inline constexpr char kMetaAlgorithm[] = "algorithm";        // ddqn | ddpg
inline constexpr char kMetaSignature[] = "network_signature";  // nn::Network::signature()
inline constexpr char kMetaOutput[] = "output";              // q_values | action
inline constexpr char kMetaActions[] = "actions";            // comma-separated names (see below)
inline constexpr char kMetaInputLayout[] = "input_layout";
inline constexpr char kMetaInputMean[] = "input_mean";       // "109,114,131" (B,G,R)
inline constexpr char kMetaCamrlVersion[] = "camrl_version";

// A tensor dimension of a graph input or output; kBatch is the symbolic batch size "N".
inline constexpr std::int64_t kBatch = -1;

// An attribute of a node.
struct OnnxAttribute {
  enum class Type { kInt, kInts, kFloat };
  std::string name;
  Type type = Type::kInt;
  std::int64_t i = 0;
  std::vector<std::int64_t> ints;
  float f = 0.f;
  static OnnxAttribute Int(std::string name, std::int64_t v);
  static OnnxAttribute Ints(std::string name, std::vector<std::int64_t> v);
  static OnnxAttribute Float(std::string name, float v);
};

// One model with one graph of float tensors, built node by node in topological order.
// Names must be unique within the graph (CHECKed for initializers and outputs).
class OnnxModelBuilder {
 public:
  explicit OnnxModelBuilder(const std::string& graph_name);
  ~OnnxModelBuilder();
  OnnxModelBuilder(const OnnxModelBuilder&) = delete;
  OnnxModelBuilder& operator=(const OnnxModelBuilder&) = delete;

  // A float graph input / output; kBatch in `dims` becomes the symbolic dimension "N".
  void AddInput(const std::string& name, const std::vector<std::int64_t>& dims);
  void AddOutput(const std::string& name, const std::vector<std::int64_t>& dims);
  // A constant float tensor, row-major over `dims` (CHECKed: values.size() = product).
  // Returns `name`.
  std::string AddInitializer(const std::string& name, const std::vector<std::int64_t>& dims,
                             const std::vector<float>& values);
  // A node of the default operator set; returns `output`.
  std::string AddNode(const std::string& op_type, const std::vector<std::string>& inputs,
                      const std::string& output, const std::vector<OnnxAttribute>& attributes = {});
  void SetMetadata(const std::string& key, const std::string& value);
  void SetDocString(const std::string& doc);
  void SetProducerVersion(const std::string& version);

  // The model file's bytes.
  std::string Serialize() const;
  // Writes Serialize() to `path` atomically (temp file in the same directory, then rename).
  // Errors name the path: a directory that does not exist or cannot be written.
  Status WriteFile(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What a model file says about itself.
struct OnnxModelInfo {
  std::string path;
  std::string producer;                        // producer_name ("camrl" for ours)
  std::int64_t opset = 0;                      // of the default domain
  std::string input;                           // the single graph input's name
  std::vector<std::int64_t> input_dims;        // kBatch for a symbolic dimension
  std::string output;                          // the single graph output's name
  std::vector<std::int64_t> output_dims;
  std::map<std::string, std::string> metadata; // metadata_props
  env::EnvKind kind = env::EnvKind::kDcs;      // metadata "env"
};

// Parses the file with the schema subset. Errors are one line naming the file: unreadable,
// not an ONNX model (garbage or truncated bytes, no graph), not exactly one input and one
// output, or no camrl metadata "env" (a model not written by `camrl export`).
StatusOr<OnnxModelInfo> ReadOnnxModelInfo(const std::string& path);

// The names of the actions of `kind`, in action-index order (discrete kinds) or the meaning
// of each continuous dimension (ccs-cont), as written under kMetaActions.
std::vector<std::string> ActionNames(env::EnvKind kind);

}  // namespace camrl::onnx_model

#endif  // CAMRL_COMMON_ONNX_ONNX_MODEL_H_
