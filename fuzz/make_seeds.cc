// Writes the binary seeds of fuzz/corpus/checkpoint and fuzz/corpus/messages (the text
// seeds of config and hpid are written by hand). Not part of the normal build:
//   ninja -C build-env fuzz_make_seeds && build-env/fuzz/fuzz_make_seeds fuzz/corpus
// Real serialised checkpoints and weights from the learners, truncated and corrupted
// copies of them, and for the FuzzedDataProvider targets inputs found by random search
// that the entry points accept (ok_*) or reject (bad_*), one of each per message type.
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "common/nn/checkpoint/checkpoint.h"
#include "common/nn/ddqn_learner.h"
#include "common/nn/pose_regressor.h"
#include "fuzz/fuzz_targets.h"
#include "idl/checkpoint.pb.h"

namespace camrl::fuzz {
namespace {

std::string g_dir;

void Write(const std::string& sub, const std::string& name, char mode, const std::string& body) {
  const std::string path = g_dir + "/" + sub + "/" + name;
  std::ofstream out(path, std::ios::binary);
  out.put(mode);
  out << body;
  std::printf("%s: %zu bytes\n", path.c_str(), body.size() + 1);
}

// Random search for an input of `mode` whose verdict is `want_ok`.
bool Search(const std::string& sub, const std::string& name, std::uint8_t mode, bool want_ok,
            Status (*fn)(const std::uint8_t*, std::size_t), std::size_t max_len) {
  std::mt19937_64 rng(std::hash<std::string>()(name));
  for (int attempt = 0; attempt < 2000000; ++attempt) {
    std::string bytes(1 + rng() % max_len, '\0');
    bytes[0] = static_cast<char>(mode);
    for (std::size_t i = 1; i < bytes.size(); ++i) bytes[i] = static_cast<char>(rng());
    if (fn(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()).ok() == want_ok) {
      Write(sub, name, bytes[0], bytes.substr(1));
      return true;
    }
  }
  std::printf("%s/%s: not found\n", sub.c_str(), name.c_str());
  return false;
}

std::string Envelope(const char* kind, const std::string& payload) {
  camrl::Envelope e;
  e.set_format_version(1);
  e.set_kind(kind);
  e.set_payload(payload);
  e.set_checksum(nn::Fnv1a64(payload.data(), payload.size()));
  return e.SerializeAsString();
}

void CheckpointSeeds() {
  nn::PoseRegressor pose{nn::PoseRegressorOptions{}};
  nn::LearnerState state = pose.Snapshot();
  state.extra["best_score"] = "1.5";
  const std::string ckpt = checkpoint::SerializeCheckpoint(state);
  Write("checkpoint", "ok_pose_checkpoint", 0, ckpt);
  Write("checkpoint", "bad_truncated_checkpoint", 0, ckpt.substr(0, 3000));

  nn::QNetworkOptions q;
  q.outputs = 5;
  nn::QNetwork qnet(q, 3);
  const std::string weights = checkpoint::SerializeWeights(qnet, 7, 70);
  Write("checkpoint", "ok_dcs_weights", 3, weights);
  Write("checkpoint", "bad_weights_as_checkpoint", 0, weights.substr(0, 2000));
  // Weights of the 7-action network: parse, but no network here has that architecture.
  q.outputs = 7;
  nn::QNetwork ccs(q, 3);
  const std::string ccs_weights = checkpoint::SerializeWeights(ccs, 1, 1);
  Write("checkpoint", "bad_wrong_architecture_weights", 3, ccs_weights);

  // Small payloads (modes 1 and 2 get a valid envelope): a DDQN checkpoint whose networks
  // carry only signatures, and a weights payload with a single mis-shaped tensor.
  CheckpointProto c;
  c.set_algorithm("ddqn");
  for (const char* role : {"online", "target"}) {
    NetworkProto* n = c.add_networks();
    n->set_role(role);
    n->set_signature(qnet.signature());
    n->set_signature_hash(nn::Fnv1a64(qnet.signature().data(), qnet.signature().size()));
  }
  c.add_optimizers()->set_kind("rmsprop");
  c.set_rng_state(nn::Rng(1).State());
  Write("checkpoint", "bad_ddqn_no_tensors_payload", 1, c.SerializeAsString());
  std::string flipped = Envelope("camrl.CheckpointProto", c.SerializeAsString());
  flipped[flipped.size() / 2] ^= 0x40;
  Write("checkpoint", "bad_checksum_checkpoint", 0, flipped);
  WeightsProto w;
  w.set_version(3);
  NetworkProto* n = w.mutable_network();
  n->set_signature(qnet.signature());
  n->set_signature_hash(nn::Fnv1a64(qnet.signature().data(), qnet.signature().size()));
  TensorProto* t = n->add_params();
  t->set_name(nn::CaptureWeights(qnet, "online").params[0].name);
  t->add_shape(2);
  t->add_data(1.f);
  Write("checkpoint", "bad_misshaped_tensor_weights_payload", 2, w.SerializeAsString());
  Write("checkpoint", "ok_rng_state", 4, nn::Rng(42).State());
  Write("checkpoint", "bad_rng_state", 4, "12 34 x");
  // FuzzedDataProvider layout: kind string from the front, integers from the back:
  // rmsprop over 0 parameters with one empty slot.
  Write("checkpoint", "ok_optimizer_state", 5, std::string("rmsprop\\A") + '\x00' + '\x01' +
                                                     std::string(8, '\0') + '\x00' + '\x00');
  Search("checkpoint", "bad_optimizer_state", 5, false, FuzzCheckpoint, 64);
}

void MessageSeeds() {
  const char* names[] = {"chunk", "request", "reply", "weights", "stats", "control", "flow"};
  // An accepted weights message: a small valid weights payload, then (read from the back)
  // a computed checksum, any architecture, the default payload limit.
  WeightsProto w;
  w.set_version(5);
  w.mutable_network()->set_signature("q_net(fuzz seed)");
  std::string tail;
  tail += '\x01';                 // ConsumeBool: default max payload
  tail += std::string(8, '\0');   // other_hash
  tail += '\x00';                 // hash_kind 0: accept any architecture
  tail += std::string(8, '\0');   // raw checksum (unused)
  tail += '\x01';                 // checksum_kind 1: PayloadChecksum(payload)
  tail += std::string(24, '\x02'); // architecture hash, learner_step, version
  Write("messages", "ok_weights", 3, Envelope("camrl.WeightsProto", w.SerializeAsString()) + tail);
  for (std::uint8_t type = 0; type < 7; ++type) {
    if (type == 3) {
      Search("messages", "bad_weights", type, false, FuzzMessages, 3000);
      continue;
    }
    Search("messages", std::string("ok_") + names[type], type, true, FuzzMessages, 3000);
    if (type != 6) Search("messages", std::string("bad_") + names[type], type, false, FuzzMessages, 3000);
  }
}

// An input the fuzz_checkpoint checks reject but ApplyWeights accepted: a checkpoint whose
// network lists one tensor twice (same shape) and omits another, so the count matched and
// the omitted tensor silently kept its random initial values.
void CraftedCrashes(const std::string& crash_dir) {
  g_dir = crash_dir;
  nn::PoseRegressor pose{nn::PoseRegressorOptions{}};
  nn::LearnerState state = pose.Snapshot();
  auto& params = state.networks[0].params;
  for (std::size_t i = 0; i < params.size(); ++i) {
    for (std::size_t j = i + 1; j < params.size(); ++j) {
      if (params[i].shape == params[j].shape) {
        std::printf("duplicating %s as %s\n", params[i].name.c_str(), params[j].name.c_str());
        params[j].name = params[i].name;
        Write("checkpoint", "duplicate_tensor_name_checkpoint", 0, checkpoint::SerializeCheckpoint(state));
        return;
      }
    }
  }
}

}  // namespace
}  // namespace camrl::fuzz

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--crafted") {
    camrl::fuzz::CraftedCrashes(argv[2]);
    return 0;
  }
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds CORPUS_DIR (e.g. fuzz/corpus) | --crafted CRASH_DIR\n");
    return 2;
  }
  camrl::fuzz::g_dir = argv[1];
  camrl::fuzz::CheckpointSeeds();
  camrl::fuzz::MessageSeeds();
  return 0;
}
