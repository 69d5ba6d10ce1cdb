#include "common/nn/checkpoint/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"
#include "idl/checkpoint.pb.h"

namespace camrl::checkpoint {

namespace {

constexpr std::uint32_t kFormatVersion = 1;
constexpr char kWeightsKind[] = "camrl.WeightsProto";
constexpr char kCheckpointKind[] = "camrl.CheckpointProto";

void ToProto(const nn::TensorValue& v, TensorProto* p) {
  p->set_name(v.name);
  for (int d : v.shape) p->add_shape(d);
  p->mutable_data()->Assign(v.data.begin(), v.data.end());
}

nn::TensorValue FromProto(const TensorProto& p) {
  nn::TensorValue v;
  v.name = p.name();
  v.shape.assign(p.shape().begin(), p.shape().end());
  v.data.assign(p.data().begin(), p.data().end());
  return v;
}

void ToProto(const nn::NetworkWeights& w, NetworkProto* p) {
  p->set_role(w.role);
  p->set_signature(w.signature);
  p->set_signature_hash(nn::Fnv1a64(w.signature.data(), w.signature.size()));
  for (const auto& t : w.params) ToProto(t, p->add_params());
  for (const auto& t : w.buffers) ToProto(t, p->add_buffers());
}

Status FromProto(const NetworkProto& p, nn::NetworkWeights* w) {
  w->role = p.role();
  w->signature = p.signature();
  if (p.signature_hash() != nn::Fnv1a64(w->signature.data(), w->signature.size()))
    return DataLossError("network '" + p.role() + "': signature hash does not match signature");
  for (const auto& t : p.params()) w->params.push_back(FromProto(t));
  for (const auto& t : p.buffers()) w->buffers.push_back(FromProto(t));
  return Status::Ok();
}

std::string Wrap(const std::string& kind, const std::string& payload, std::uint64_t sig_hash) {
  Envelope e;
  e.set_format_version(kFormatVersion);
  e.set_kind(kind);
  e.set_checksum(nn::Fnv1a64(payload.data(), payload.size()));
  e.set_signature_hash(sig_hash);
  e.set_payload(payload);
  return e.SerializeAsString();
}

// Parses and verifies the envelope; the payload is returned in e->payload().
Status Unwrap(std::string_view bytes, const std::string& kind, Envelope* e) {
  if (bytes.empty()) return DataLossError("empty payload");
  if (!e->ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    return DataLossError("truncated or corrupt (envelope does not parse, " +
                         std::to_string(bytes.size()) + " bytes)");
  if (e->format_version() != kFormatVersion)
    return DataLossError("unknown format version " + std::to_string(e->format_version()));
  if (e->kind() != kind)
    return InvalidArgumentError("holds '" + e->kind() + "', expected '" + kind + "'");
  const std::string& p = e->payload();
  if (nn::Fnv1a64(p.data(), p.size()) != e->checksum())
    return DataLossError("checksum mismatch (corrupt or truncated payload)");
  return Status::Ok();
}

}  // namespace

std::string SerializeWeights(const nn::Network& net, std::int64_t version,
                             std::int64_t learner_step) {
  WeightsProto w;
  w.set_version(version);
  w.set_learner_step(learner_step);
  ToProto(nn::CaptureWeights(net, "online"), w.mutable_network());
  return Wrap(kWeightsKind, w.SerializeAsString(), net.signature_hash());
}

namespace {
Status ParseWeights(std::string_view bytes, WeightsProto* w, WeightsInfo* info) {
  Envelope e;
  CAMRL_RETURN_IF_ERROR(Unwrap(bytes, kWeightsKind, &e));
  if (!w->ParseFromString(e.payload())) return DataLossError("weights payload does not parse");
  info->version = w->version();
  info->learner_step = w->learner_step();
  info->signature = w->network().signature();
  info->signature_hash = w->network().signature_hash();
  return Status::Ok();
}
}  // namespace

StatusOr<WeightsInfo> PeekWeights(std::string_view bytes) {
  WeightsProto w;
  WeightsInfo info;
  CAMRL_RETURN_IF_ERROR(ParseWeights(bytes, &w, &info).WithContext("weights"));
  return info;
}

Status LoadWeights(std::string_view bytes, nn::Network* net, WeightsInfo* info) {
  WeightsProto w;
  WeightsInfo local;
  CAMRL_RETURN_IF_ERROR(ParseWeights(bytes, &w, &local).WithContext("weights"));
  nn::NetworkWeights weights;
  CAMRL_RETURN_IF_ERROR(FromProto(w.network(), &weights).WithContext("weights"));
  CAMRL_RETURN_IF_ERROR(nn::ApplyWeights(weights, net).WithContext("weights"));
  if (info != nullptr) *info = local;
  return Status::Ok();
}

std::string SerializeCheckpoint(const nn::LearnerState& s) {
  CheckpointProto c;
  c.set_algorithm(s.algorithm);
  for (const auto& n : s.networks) ToProto(n, c.add_networks());
  for (const auto& o : s.optimizers) {
    OptimizerProto* op = c.add_optimizers();
    op->set_kind(o.kind);
    op->set_step(o.step);
    for (std::size_t i = 0; i < o.slots.size(); ++i) {
      nn::TensorValue v{"slot" + std::to_string(i), {int(o.slots[i].size())}, o.slots[i]};
      ToProto(v, op->add_slots());
    }
  }
  c.set_learner_step(s.learner_step);
  c.set_env_steps(s.env_steps);
  c.set_rng_state(s.rng_state);
  for (const auto& [k, v] : s.extra) (*c.mutable_extra())[k] = v;
  return Wrap(kCheckpointKind, c.SerializeAsString(), 0);
}

StatusOr<nn::LearnerState> ParseCheckpoint(std::string_view bytes) {
  Envelope e;
  CAMRL_RETURN_IF_ERROR(Unwrap(bytes, kCheckpointKind, &e));
  CheckpointProto c;
  if (!c.ParseFromString(e.payload())) return DataLossError("checkpoint payload does not parse");
  nn::LearnerState s;
  s.algorithm = c.algorithm();
  for (const auto& n : c.networks()) {
    nn::NetworkWeights w;
    CAMRL_RETURN_IF_ERROR(FromProto(n, &w));
    s.networks.push_back(std::move(w));
  }
  for (const auto& op : c.optimizers()) {
    nn::OptimizerState o;
    o.kind = op.kind();
    o.step = op.step();
    for (const auto& slot : op.slots()) o.slots.emplace_back(slot.data().begin(), slot.data().end());
    s.optimizers.push_back(std::move(o));
  }
  s.learner_step = c.learner_step();
  s.env_steps = c.env_steps();
  s.rng_state = c.rng_state();
  for (const auto& [k, v] : c.extra()) s.extra[k] = v;
  return s;
}

Status SaveCheckpointFile(const std::string& path, const nn::LearnerState& state) {
  return WriteFileAtomically(path, SerializeCheckpoint(state));
}

StatusOr<nn::LearnerState> LoadCheckpointFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("checkpoint " + path + ": cannot open");
  std::ostringstream buf;
  buf << in.rdbuf();
  StatusOr<nn::LearnerState> s = ParseCheckpoint(buf.str());
  if (!s.ok()) return s.status().WithContext("checkpoint " + path);
  return s;
}

}  // namespace camrl::checkpoint
