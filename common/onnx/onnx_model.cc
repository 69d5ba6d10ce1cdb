#include "common/onnx/onnx_model.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "common/atomic_file.h"
#include "idl/onnx.pb.h"

namespace camrl::onnx_model {

OnnxAttribute OnnxAttribute::Int(std::string name, std::int64_t v) {
  OnnxAttribute a;
  a.name = std::move(name);
  a.type = Type::kInt;
  a.i = v;
  return a;
}

OnnxAttribute OnnxAttribute::Ints(std::string name, std::vector<std::int64_t> v) {
  OnnxAttribute a;
  a.name = std::move(name);
  a.type = Type::kInts;
  a.ints = std::move(v);
  return a;
}

OnnxAttribute OnnxAttribute::Float(std::string name, float v) {
  OnnxAttribute a;
  a.name = std::move(name);
  a.type = Type::kFloat;
  a.f = v;
  return a;
}

struct OnnxModelBuilder::Impl {
  ::onnx::ModelProto model;
  std::set<std::string> names;  // values defined so far (inputs, initializers, node outputs)
};

namespace {

void SetFloatType(const std::vector<std::int64_t>& dims, ::onnx::ValueInfoProto* v) {
  ::onnx::TypeProto::Tensor* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(::onnx::TensorProto::FLOAT);
  ::onnx::TensorShapeProto* shape = t->mutable_shape();
  for (std::int64_t d : dims) {
    if (d == kBatch) {
      shape->add_dim()->set_dim_param("N");
    } else {
      shape->add_dim()->set_dim_value(d);
    }
  }
}

std::vector<std::int64_t> DimsOf(const ::onnx::ValueInfoProto& v) {
  std::vector<std::int64_t> dims;
  if (!v.type().has_tensor_type()) return dims;
  for (const auto& d : v.type().tensor_type().shape().dim()) {
    dims.push_back(d.has_dim_value() ? d.dim_value() : kBatch);
  }
  return dims;
}

}  // namespace

OnnxModelBuilder::OnnxModelBuilder(const std::string& graph_name) : impl_(std::make_unique<Impl>()) {
  ::onnx::ModelProto& m = impl_->model;
  m.set_ir_version(kIrVersion);
  m.set_producer_name("camrl");
  m.set_model_version(1);
  ::onnx::OperatorSetIdProto* opset = m.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOpsetVersion);
  m.mutable_graph()->set_name(graph_name);
}

OnnxModelBuilder::~OnnxModelBuilder() = default;

void OnnxModelBuilder::AddInput(const std::string& name, const std::vector<std::int64_t>& dims) {
  CAMRL_CHECK(impl_->names.insert(name).second);
  ::onnx::ValueInfoProto* v = impl_->model.mutable_graph()->add_input();
  v->set_name(name);
  SetFloatType(dims, v);
}

void OnnxModelBuilder::AddOutput(const std::string& name, const std::vector<std::int64_t>& dims) {
  ::onnx::ValueInfoProto* v = impl_->model.mutable_graph()->add_output();
  v->set_name(name);
  SetFloatType(dims, v);
}

std::string OnnxModelBuilder::AddInitializer(const std::string& name,
                                             const std::vector<std::int64_t>& dims,
                                             const std::vector<float>& values) {
  std::int64_t count = 1;
  for (std::int64_t d : dims) count *= d;
  CAMRL_CHECK(count == static_cast<std::int64_t>(values.size()));
  CAMRL_CHECK(impl_->names.insert(name).second);
  ::onnx::TensorProto* t = impl_->model.mutable_graph()->add_initializer();
  t->set_name(name);
  t->set_data_type(::onnx::TensorProto::FLOAT);
  for (std::int64_t d : dims) t->add_dims(d);
  // raw_data is little-endian; so is every machine camrl builds for (x86-64).
  static_assert(sizeof(float) == 4, "float32");
  t->set_raw_data(values.data(), values.size() * sizeof(float));
  return name;
}

std::string OnnxModelBuilder::AddNode(const std::string& op_type, const std::vector<std::string>& inputs,
                                      const std::string& output,
                                      const std::vector<OnnxAttribute>& attributes) {
  for (const std::string& in : inputs) CAMRL_CHECK(impl_->names.count(in) == 1);
  CAMRL_CHECK(impl_->names.insert(output).second);
  ::onnx::NodeProto* n = impl_->model.mutable_graph()->add_node();
  n->set_op_type(op_type);
  n->set_name(output);  // one output per node: name the node after it
  for (const std::string& in : inputs) n->add_input(in);
  n->add_output(output);
  for (const OnnxAttribute& a : attributes) {
    ::onnx::AttributeProto* p = n->add_attribute();
    p->set_name(a.name);
    switch (a.type) {
      case OnnxAttribute::Type::kInt:
        p->set_type(::onnx::AttributeProto::INT);
        p->set_i(a.i);
        break;
      case OnnxAttribute::Type::kInts:
        p->set_type(::onnx::AttributeProto::INTS);
        for (std::int64_t v : a.ints) p->add_ints(v);
        break;
      case OnnxAttribute::Type::kFloat:
        p->set_type(::onnx::AttributeProto::FLOAT);
        p->set_f(a.f);
        break;
    }
  }
  return output;
}

void OnnxModelBuilder::SetMetadata(const std::string& key, const std::string& value) {
  for (auto& e : *impl_->model.mutable_metadata_props()) {
    if (e.key() == key) {
      e.set_value(value);
      return;
    }
  }
  ::onnx::StringStringEntryProto* e = impl_->model.add_metadata_props();
  e->set_key(key);
  e->set_value(value);
}

void OnnxModelBuilder::SetDocString(const std::string& doc) { impl_->model.set_doc_string(doc); }

void OnnxModelBuilder::SetProducerVersion(const std::string& version) {
  impl_->model.set_producer_version(version);
}

std::string OnnxModelBuilder::Serialize() const { return impl_->model.SerializeAsString(); }

Status OnnxModelBuilder::WriteFile(const std::string& path) const {
  return WriteFileAtomically(path, Serialize());
}

StatusOr<OnnxModelInfo> ReadOnnxModelInfo(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("model " + path + ": cannot open");
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string bytes = buf.str();
  ::onnx::ModelProto m;
  // Protobuf accepts many byte strings (even an empty one) as some message, so a parse that
  // succeeds is checked for what every model has: an IR version, an opset and a graph.
  if (bytes.empty() || !m.ParseFromString(bytes) || m.ir_version() <= 0 || !m.has_graph() ||
      m.opset_import_size() == 0 || m.graph().node_size() == 0) {
    return DataLossError("model " + path + ": not an ONNX model (truncated or corrupt file?)");
  }
  OnnxModelInfo info;
  info.path = path;
  info.producer = m.producer_name();
  for (const auto& o : m.opset_import()) {
    if (o.domain().empty() || o.domain() == "ai.onnx") info.opset = o.version();
  }
  const ::onnx::GraphProto& g = m.graph();
  // Initializers may be listed among the inputs (IR < 4 requires it); the real input is not one.
  std::set<std::string> constants;
  for (const auto& t : g.initializer()) constants.insert(t.name());
  std::vector<const ::onnx::ValueInfoProto*> inputs;
  for (const auto& v : g.input()) {
    if (constants.count(v.name()) == 0) inputs.push_back(&v);
  }
  if (inputs.size() != 1 || g.output_size() != 1) {
    return InvalidArgumentError("model " + path + ": has " + std::to_string(inputs.size()) + " inputs and " +
                                std::to_string(g.output_size()) +
                                " outputs; an exported agent has one of each (camrl export)");
  }
  info.input = inputs[0]->name();
  info.input_dims = DimsOf(*inputs[0]);
  info.output = g.output(0).name();
  info.output_dims = DimsOf(g.output(0));
  for (const auto& e : m.metadata_props()) info.metadata[e.key()] = e.value();
  auto env = info.metadata.find(kMetaEnv);
  if (env == info.metadata.end()) {
    return InvalidArgumentError("model " + path + ": no '" + std::string(kMetaEnv) +
                                "' metadata, so no action meaning (write it with camrl export)");
  }
  StatusOr<env::EnvKind> kind = env::ParseEnvKind(env->second);
  if (!kind.ok()) return kind.status().WithContext("model " + path + ": metadata env");
  info.kind = *kind;
  return info;
}

std::vector<std::string> ActionNames(env::EnvKind kind) {
  switch (kind) {
    case env::EnvKind::kDcs:
      return {"stay", "tilt_down", "tilt_up", "pan_down", "pan_up"};
    case env::EnvKind::kCcs:
      return {"stay", "down(cy+5)", "up(cy-5)", "right(cx+5)", "left(cx-5)", "zoom_in(z-10)", "zoom_out(z+10)"};
    case env::EnvKind::kCcsCont:
      return {"dx(cx+20*a)", "dy(cy+20*a)", "dz(z+20*a)"};
  }
  return {};
}

}  // namespace camrl::onnx_model
