#include "common/nn/learner_state.h"

#include <set>

namespace camrl::nn {

namespace {
void Capture(const ParamSet& set, std::vector<TensorValue>* out) {
  for (const TensorInfo& t : set.tensors()) {
    TensorValue v;
    v.name = t.name;
    v.shape = t.shape;
    v.data.assign(set.data(t.offset), set.data(t.offset) + t.size);
    out->push_back(std::move(v));
  }
}

std::string ShapeString(const std::vector<int>& s) {
  std::string r = "(";
  for (std::size_t i = 0; i < s.size(); ++i) r += (i ? "," : "") + std::to_string(s[i]);
  return r + ")";
}

Status Check(const ParamSet& set, const std::vector<TensorValue>& in, const char* what) {
  if (in.size() != set.tensors().size())
    return InvalidArgumentError(std::string(what) + ": has " + std::to_string(in.size()) +
                                " tensors, the network has " +
                                std::to_string(set.tensors().size()));
  // The count matches, so with distinct names every tensor of the network is written once;
  // a name listed twice would leave another tensor at its initial values.
  std::set<std::string> seen;
  for (const TensorValue& v : in) {
    if (!seen.insert(v.name).second)
      return InvalidArgumentError(std::string(what) + ": tensor '" + v.name + "' is listed twice");
    const TensorInfo* t = set.Find(v.name);
    if (t == nullptr)
      return InvalidArgumentError(std::string(what) + ": unknown tensor '" + v.name + "'");
    if (t->shape != v.shape)
      return InvalidArgumentError(std::string(what) + ": tensor '" + v.name + "' has shape " +
                                  ShapeString(v.shape) + " but the network expects " +
                                  ShapeString(t->shape));
    if (v.data.size() != t->size)
      return InvalidArgumentError(std::string(what) + ": tensor '" + v.name + "' has " +
                                  std::to_string(v.data.size()) + " values, shape needs " +
                                  std::to_string(t->size));
  }
  return Status::Ok();
}

// "dueling" or "plain" for a q_net signature, "" for other networks.
std::string HeadKind(const std::string& signature) {
  if (signature.rfind("q_net(", 0) != 0) return "";
  return signature.find(",head=dueling") != std::string::npos ? "dueling" : "plain";
}

void Apply(const std::vector<TensorValue>& in, ParamSet* set) {
  for (const TensorValue& v : in) {
    const TensorInfo* t = set->Find(v.name);
    std::copy(v.data.begin(), v.data.end(), set->data(t->offset));
  }
}
}  // namespace

NetworkWeights CaptureWeights(const Network& net, const std::string& role) {
  NetworkWeights w;
  w.role = role;
  w.signature = net.signature();
  Capture(net.params(), &w.params);
  Capture(net.buffers(), &w.buffers);
  return w;
}

Status CheckLearnerState(const LearnerState& s, const char* algorithm, std::size_t networks,
                         std::size_t optimizers) {
  if (s.algorithm != algorithm)
    return InvalidArgumentError("algorithm mismatch: file has '" + s.algorithm +
                                "' but this process runs '" + algorithm + "'");
  if (s.networks.size() != networks || s.optimizers.size() != optimizers)
    return InvalidArgumentError("expected " + std::to_string(networks) + " networks and " +
                                std::to_string(optimizers) + " optimizers, file has " +
                                std::to_string(s.networks.size()) + " and " +
                                std::to_string(s.optimizers.size()));
  return Status::Ok();
}

Status ApplyWeights(const NetworkWeights& weights, Network* net) {
  const std::string file_head = HeadKind(weights.signature), net_head = HeadKind(net->signature());
  if (file_head != net_head)
    return InvalidArgumentError("Q head mismatch: file has a " + file_head + " head (" +
                                weights.signature + ") but this process builds a " + net_head +
                                " head (" + net->signature() + "); set learner.dueling to " +
                                (file_head == "dueling" ? "true" : "false") + " to load it");
  if (weights.signature != net->signature())
    return InvalidArgumentError("architecture mismatch: file has " + weights.signature +
                                " but this process builds " + net->signature());
  CAMRL_RETURN_IF_ERROR(Check(net->params(), weights.params, "parameters"));
  CAMRL_RETURN_IF_ERROR(Check(net->buffers(), weights.buffers, "buffers"));
  Apply(weights.params, &net->params());
  Apply(weights.buffers, &net->buffers());
  return Status::Ok();
}

}  // namespace camrl::nn
