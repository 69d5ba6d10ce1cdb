// Checkpoint files and weight payloads: nn::LearnerState / nn::Network <-> the protobuf
// messages of idl/checkpoint.proto, inside a checksummed Envelope.
//
// Every failure is a Status naming what is wrong (truncated, checksum, wrong kind,
// architecture mismatch with both signatures, missing tensor, shape); nothing is applied
// to a network unless the whole payload checked out.
#ifndef CAMRL_COMMON_NN_CHECKPOINT_CHECKPOINT_H_
#define CAMRL_COMMON_NN_CHECKPOINT_CHECKPOINT_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "common/nn/learner_state.h"
#include "common/nn/network.h"
#include "common/status.h"

namespace camrl::checkpoint {

// ---- weights payload (what the learner broadcasts) ----
struct WeightsInfo {
  std::int64_t version = 0;
  std::int64_t learner_step = 0;
  std::string signature;
  std::uint64_t signature_hash = 0;
};

// Serialises the parameters and BN statistics of `net` (no optimizer state).
std::string SerializeWeights(const nn::Network& net, std::int64_t version,
                             std::int64_t learner_step);
// Checks envelope, checksum and signature, then loads into `net` (unchanged on error).
Status LoadWeights(std::string_view bytes, nn::Network* net, WeightsInfo* info = nullptr);
// Reads only the header fields (checks envelope and checksum).
StatusOr<WeightsInfo> PeekWeights(std::string_view bytes);

// ---- full learner checkpoints ----
std::string SerializeCheckpoint(const nn::LearnerState& state);
StatusOr<nn::LearnerState> ParseCheckpoint(std::string_view bytes);

// Written atomically: temp file in the same directory, fsync, rename, fsync(dir).
Status SaveCheckpointFile(const std::string& path, const nn::LearnerState& state);
// Errors are prefixed with the path.
StatusOr<nn::LearnerState> LoadCheckpointFile(const std::string& path);

// Load + learner.Restore(), errors prefixed "checkpoint <path>: ".
// Learner: DdqnLearner, DdpgLearner or PoseRegressor.
template <typename Learner>
Status RestoreLearnerFromFile(const std::string& path, Learner* learner,
                              nn::LearnerState* loaded = nullptr) {
  StatusOr<nn::LearnerState> state = LoadCheckpointFile(path);
  if (!state.ok()) return state.status();
  Status s = learner->Restore(*state);
  if (!s.ok()) return s.WithContext("checkpoint " + path);
  if (loaded != nullptr) *loaded = std::move(state).value();
  return Status::Ok();
}

}  // namespace camrl::checkpoint

#endif  // CAMRL_COMMON_NN_CHECKPOINT_CHECKPOINT_H_
