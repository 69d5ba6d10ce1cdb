// Fuzz target: checkpoint files and weight payloads (common/nn/checkpoint) and what loads
// them: the learners' Restore, LoadWeights into the real networks, Rng and optimizer state.
#include <fuzzer/FuzzedDataProvider.h>
#include <google/protobuf/stubs/logging.h>

#include <cstring>
#include <memory>
#include <string>
#include <string_view>

#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/ddpg_learner.h"
#include "common/nn/ddqn_learner.h"
#include "common/nn/params.h"
#include "common/nn/pose_regressor.h"
#include "fuzz/fuzz_targets.h"
#include "idl/checkpoint.pb.h"

namespace camrl::fuzz {
namespace {

enum Mode { kRawCheckpoint, kCheckpointPayload, kWeightsPayload, kRawWeights, kRngState, kOptimizer, kModes };

// A valid envelope around `payload`, so the fuzzer reaches past the checksum.
std::string Envelope(const char* kind, std::string_view payload) {
  camrl::Envelope e;
  e.set_format_version(1);
  e.set_kind(kind);
  e.set_payload(std::string(payload));
  e.set_checksum(nn::Fnv1a64(payload.data(), payload.size()));
  return e.SerializeAsString();
}

bool SameFloats(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

const nn::TensorValue* Find(const std::vector<nn::TensorValue>& ts, const std::string& name) {
  for (const auto& t : ts) if (t.name == name) return &t;
  return nullptr;
}

// After a successful load, every tensor of the network holds what the input said.
void CheckLoaded(const nn::NetworkWeights& loaded, const nn::NetworkWeights& input) {
  CAMRL_CHECK(loaded.signature == input.signature);
  for (const auto* set : {&loaded.params, &loaded.buffers}) {
    const auto& in = set == &loaded.params ? input.params : input.buffers;
    CAMRL_CHECK(set->size() == in.size());
    for (const nn::TensorValue& t : *set) {
      const nn::TensorValue* src = Find(in, t.name);
      CAMRL_CHECK(src != nullptr && src->shape == t.shape && SameFloats(src->data, t.data));
    }
  }
}

// The same tensors in the same order (what a serialise + parse round trip must keep).
void CheckSameOrder(const nn::NetworkWeights& a, const nn::NetworkWeights& b) {
  CAMRL_CHECK(a.role == b.role && a.signature == b.signature);
  CAMRL_CHECK(a.params.size() == b.params.size() && a.buffers.size() == b.buffers.size());
  for (const auto* set : {&a.params, &a.buffers}) {
    const auto& other = set == &a.params ? b.params : b.buffers;
    for (std::size_t i = 0; i < set->size(); ++i) {
      CAMRL_CHECK((*set)[i].name == other[i].name && (*set)[i].shape == other[i].shape &&
                  SameFloats((*set)[i].data, other[i].data));
    }
  }
}

// Serialise + parse must give back the same state.
void CheckRoundTrip(const nn::LearnerState& s) {
  StatusOr<nn::LearnerState> again = checkpoint::ParseCheckpoint(checkpoint::SerializeCheckpoint(s));
  CAMRL_CHECK(again.ok());
  CAMRL_CHECK(again->algorithm == s.algorithm && again->learner_step == s.learner_step &&
              again->env_steps == s.env_steps && again->rng_state == s.rng_state && again->extra == s.extra);
  CAMRL_CHECK(again->networks.size() == s.networks.size() && again->optimizers.size() == s.optimizers.size());
  for (std::size_t i = 0; i < s.networks.size(); ++i) CheckSameOrder(again->networks[i], s.networks[i]);
  for (std::size_t i = 0; i < s.optimizers.size(); ++i) {
    const auto &a = again->optimizers[i], &b = s.optimizers[i];
    CAMRL_CHECK(a.kind == b.kind && a.step == b.step && a.slots.size() == b.slots.size());
    for (std::size_t j = 0; j < a.slots.size(); ++j) CAMRL_CHECK(SameFloats(a.slots[j], b.slots[j]));
  }
}

// Restore into `learner`; on success its snapshot must be what the file said.
template <typename Learner>
Status TryRestore(Learner* learner, const nn::LearnerState& s) {
  Status st = learner->Restore(s);
  if (!st.ok()) {
    CAMRL_CHECK(!st.message().empty());
    return st;
  }
  const nn::LearnerState snap = learner->Snapshot();
  CAMRL_CHECK(snap.learner_step == s.learner_step && snap.networks.size() == s.networks.size());
  for (std::size_t i = 0; i < s.networks.size(); ++i) CheckLoaded(snap.networks[i], s.networks[i]);
  for (std::size_t i = 0; i < s.optimizers.size(); ++i) {
    CAMRL_CHECK(snap.optimizers[i].slots.size() == s.optimizers[i].slots.size());
    for (std::size_t j = 0; j < s.optimizers[i].slots.size(); ++j)
      CAMRL_CHECK(SameFloats(snap.optimizers[i].slots[j], s.optimizers[i].slots[j]));
  }
  return st;
}

// The learners and networks of the default (paper) architecture, built once.
struct Targets {
  nn::DdqnLearner ddqn{[] { nn::DdqnOptions o; o.network.outputs = 5; return o; }()};
  nn::DdpgLearner ddpg{nn::DdpgOptions{}};
  nn::PoseRegressor pose{nn::PoseRegressorOptions{}};
  nn::QNetwork qnet{[] { nn::QNetworkOptions o; o.outputs = 5; return o; }(), 1};
  nn::ActorCritic actor_critic{nn::ActorCriticOptions{}, 1};
};
Targets& GetTargets() {
  static Targets* t = new Targets;
  return *t;
}

Status FuzzCheckpointBytes(std::string_view bytes) {
  StatusOr<nn::LearnerState> s = checkpoint::ParseCheckpoint(bytes);
  if (!s.ok()) {
    CAMRL_CHECK(!s.status().message().empty());
    return s.status();
  }
  CheckRoundTrip(*s);
  Targets& t = GetTargets();
  Status a = TryRestore(&t.ddqn, *s), b = TryRestore(&t.ddpg, *s), c = TryRestore(&t.pose, *s);
  if (a.ok()) return a;
  if (b.ok()) return b;
  return c;
}

// The tensors of a weights payload as the file has them (parsed here, independently).
nn::NetworkWeights PayloadTensors(std::string_view bytes) {
  camrl::Envelope e;
  WeightsProto w;
  CAMRL_CHECK(e.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())));
  CAMRL_CHECK(w.ParseFromString(e.payload()));
  nn::NetworkWeights out;
  out.signature = w.network().signature();
  for (const auto* in : {&w.network().params(), &w.network().buffers()}) {
    auto* dst = in == &w.network().params() ? &out.params : &out.buffers;
    for (const TensorProto& t : *in) {
      dst->push_back({t.name(), {t.shape().begin(), t.shape().end()}, {t.data().begin(), t.data().end()}});
    }
  }
  return out;
}

template <typename Net>
Status LoadInto(std::string_view bytes, Net* net) {
  checkpoint::WeightsInfo info;
  Status st = checkpoint::LoadWeights(bytes, net, &info);
  if (!st.ok()) {
    CAMRL_CHECK(!st.message().empty());
    return st;
  }
  CAMRL_CHECK(info.signature == net->signature());
  CheckLoaded(nn::CaptureWeights(*net, "online"), PayloadTensors(bytes));
  return st;
}

Status FuzzWeightsBytes(std::string_view bytes) {
  StatusOr<checkpoint::WeightsInfo> peek = checkpoint::PeekWeights(bytes);
  Targets& t = GetTargets();
  Status q = LoadInto(bytes, &t.qnet), ac = LoadInto(bytes, &t.actor_critic);
  if (!peek.ok()) CAMRL_CHECK(!q.ok() && !ac.ok());  // nothing loads what does not parse
  if (q.ok()) return q;
  return ac;
}

Status FuzzRng(const std::string& text) {
  nn::Rng rng(7);
  const std::string before = rng.State();
  if (!rng.Restore(text)) {
    CAMRL_CHECK(rng.State() == before);  // unchanged on failure
    return InvalidArgumentError("bad rng state");
  }
  nn::Rng copy;
  CAMRL_CHECK(copy.Restore(rng.State()));
  for (int i = 0; i < 4; ++i) CAMRL_CHECK(copy.Next() == rng.Next());
  return Status::Ok();
}

Status FuzzOptimizer(FuzzedDataProvider* in) {
  nn::OptimizerOptions options;
  options.kind = in->ConsumeBool() ? nn::OptimizerKind::kAdam : nn::OptimizerKind::kRmsProp;
  const std::size_t size = in->ConsumeIntegralInRange<std::size_t>(0, 64);
  nn::Optimizer opt(options, 0, size);
  nn::OptimizerState st;
  st.kind = in->ConsumeRandomLengthString(16);
  st.step = in->ConsumeIntegral<std::int64_t>();
  const int slots = in->ConsumeIntegralInRange<int>(0, 3);
  for (int i = 0; i < slots; ++i) {
    std::vector<float> v(in->ConsumeIntegralInRange<std::size_t>(0, 70));
    for (float& f : v) f = in->ConsumeFloatingPoint<float>();
    st.slots.push_back(std::move(v));
  }
  if (!opt.Load(st)) return InvalidArgumentError("optimizer state rejected");
  const nn::OptimizerState saved = opt.Save();
  CAMRL_CHECK(saved.kind == st.kind && saved.step == st.step && saved.slots.size() == st.slots.size());
  for (std::size_t i = 0; i < st.slots.size(); ++i) CAMRL_CHECK(SameFloats(saved.slots[i], st.slots[i]));
  return Status::Ok();
}

}  // namespace

Status FuzzCheckpoint(const std::uint8_t* data, std::size_t size) {
  // protobuf logs every invalid UTF-8 string it parses; the statuses say enough.
  static const bool silenced = [] {
    google::protobuf::SetLogHandler([](google::protobuf::LogLevel, const char*, int, const std::string&) {});
    return true;
  }();
  (void)silenced;
  if (size == 0) return InvalidArgumentError("empty input");
  const std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % kModes) {
    case kRawCheckpoint: return FuzzCheckpointBytes(rest);
    case kCheckpointPayload: return FuzzCheckpointBytes(Envelope("camrl.CheckpointProto", rest));
    case kWeightsPayload: return FuzzWeightsBytes(Envelope("camrl.WeightsProto", rest));
    case kRawWeights: return FuzzWeightsBytes(rest);
    case kRngState: return FuzzRng(std::string(rest));
    default: {
      FuzzedDataProvider in(data + 1, size - 1);
      return FuzzOptimizer(&in);
    }
  }
}

}  // namespace camrl::fuzz

CAMRL_FUZZ_MAIN(FuzzCheckpoint)
