// Validation of every incoming message, on the plain structs of messages.h and free of
// DDS, so the replay service, the actors and a fuzzer share one definition of "well
// formed". Each function returns OK or an InvalidArgument status whose message names the
// field and the problem; ValidateChunk also reports a short reason tag for counters.
#ifndef CAMRL_COMMON_MESSAGES_VALIDATE_H_
#define CAMRL_COMMON_MESSAGES_VALIDATE_H_

#include <cstdint>

#include "common/status.h"
#include "common/messages/messages.h"

namespace camrl::transport {

// What the receiver expects of a trajectory chunk.
struct ChunkLimits {
  // Discrete envs: number of actions (5 DCS, 7 CCS); actions must be in [0, num_actions).
  // 0 means continuous: then action_dim must equal continuous_dim and every component
  // must be finite and in [-max_abs_action, max_abs_action].
  int num_actions = 5;
  int continuous_dim = 3;
  int max_steps = 64;             // chunk length K: 1 <= num_steps <= max_steps
  float max_abs_reward = 1000.f;  // |reward| above this is rejected (rewards are O(1))
  // 1: the policy's range; env::kMaxUnclippedAction with actor.clip_noisy_action false.
  float max_abs_action = 1.f;
};

// Why a chunk was rejected: one counter per value in the replay's stats.
enum class ChunkRejectReason {
  kNone = 0,
  kStepCount,       // zero steps or more than max_steps
  kFrameSize,       // frames is not (num_steps + 1) * kFrameBytes
  kFieldSize,       // errors/terminals/actions length disagrees with num_steps
  kActionKind,      // discrete chunk for a continuous env or the reverse, wrong action_dim
  kActionRange,     // action outside [0, num_actions) or beyond max_abs_action, or non-finite
  kNonFinite,       // NaN/Inf (or beyond max_abs_reward) reward or error
  kCount
};

// "step_count", "frame_size", ...: names used as stats keys ("rejected_<name>").
const char* ChunkRejectReasonName(ChunkRejectReason reason);

// OK, or InvalidArgument naming the field; `*reason` (if given) is set either way.
Status ValidateChunk(const TrajectoryChunk& chunk, const ChunkLimits& limits,
                     ChunkRejectReason* reason = nullptr);

// batch_size in [1, max_batch].
Status ValidateSampleRequest(const SampleRequest& request, std::uint32_t max_batch);

// Every vector sized for batch_size and action_dim; rewards finite; when expected_action_dim
// >= 0 the batch must have that action_dim.
Status ValidateSampleBatch(const SampleBatch& batch, int expected_action_dim = -1);

// Checksum matches the payload, payload non-empty and at most max_payload_bytes, and the
// architecture hash equals expected_architecture_hash unless that is 0 (accept any).
Status ValidateWeights(const Weights& weights, std::uint64_t expected_architecture_hash,
                       std::size_t max_payload_bytes = std::size_t{256} << 20);

// Role non-empty, names non-empty, values finite.
Status ValidateRoleStats(const RoleStats& stats);

// The reason of a stop request may be at most this long.
inline constexpr std::size_t kMaxControlReasonBytes = 4096;
// command is a known ControlCommand (1 = stop) and the reason at most
// kMaxControlReasonBytes. A reader ignores (and counts) a control message that fails.
Status ValidateControl(const ControlMessage& control);

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_MESSAGES_VALIDATE_H_
