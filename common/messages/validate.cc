#include "common/messages/validate.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace camrl::transport {
namespace {

Status Reject(ChunkRejectReason why, ChunkRejectReason* reason, std::string message) {
  if (reason) *reason = why;
  return InvalidArgumentError("chunk: " + message);
}

std::string Str(std::size_t v) { return std::to_string(v); }

}  // namespace

const char* ChunkRejectReasonName(ChunkRejectReason reason) {
  switch (reason) {
    case ChunkRejectReason::kNone: return "none";
    case ChunkRejectReason::kStepCount: return "step_count";
    case ChunkRejectReason::kFrameSize: return "frame_size";
    case ChunkRejectReason::kFieldSize: return "field_size";
    case ChunkRejectReason::kActionKind: return "action_kind";
    case ChunkRejectReason::kActionRange: return "action_range";
    case ChunkRejectReason::kNonFinite: return "non_finite";
    case ChunkRejectReason::kCount: break;
  }
  return "unknown";
}

Status ValidateChunk(const TrajectoryChunk& c, const ChunkLimits& limits,
                     ChunkRejectReason* reason) {
  using R = ChunkRejectReason;
  if (reason) *reason = R::kNone;
  const std::size_t n = c.rewards.size();
  if (n == 0 || n > static_cast<std::size_t>(limits.max_steps)) {
    return Reject(R::kStepCount, reason,
                  "rewards: " + Str(n) + " steps, expected 1.." + std::to_string(limits.max_steps));
  }
  if (c.frames.size() != (n + 1) * kFrameBytes) {
    return Reject(R::kFrameSize, reason,
                  "frames: " + Str(c.frames.size()) + " bytes, expected (" + Str(n) + " + 1) x " +
                      Str(kFrameBytes));
  }
  if (c.errors.size() != n) {
    return Reject(R::kFieldSize, reason, "errors: " + Str(c.errors.size()) + " entries for " + Str(n) + " steps");
  }
  if (c.terminals.size() != n) {
    return Reject(R::kFieldSize, reason,
                  "terminals: " + Str(c.terminals.size()) + " entries for " + Str(n) + " steps");
  }
  if (limits.num_actions > 0) {
    if (c.action_dim != 0 || !c.continuous_actions.empty()) {
      return Reject(R::kActionKind, reason, "continuous actions sent to a discrete environment");
    }
    if (c.actions.size() != n) {
      return Reject(R::kFieldSize, reason, "actions: " + Str(c.actions.size()) + " entries for " + Str(n) + " steps");
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (c.actions[i] < 0 || c.actions[i] >= limits.num_actions) {
        return Reject(R::kActionRange, reason,
                      "actions[" + Str(i) + "] = " + std::to_string(c.actions[i]) + ", expected 0.." +
                          std::to_string(limits.num_actions - 1));
      }
    }
  } else {
    if (c.action_dim != static_cast<std::uint32_t>(limits.continuous_dim) || !c.actions.empty()) {
      return Reject(R::kActionKind, reason,
                    "action_dim " + std::to_string(c.action_dim) + ", expected continuous dim " +
                        std::to_string(limits.continuous_dim));
    }
    if (c.continuous_actions.size() != n * c.action_dim) {
      return Reject(R::kFieldSize, reason,
                    "continuous_actions: " + Str(c.continuous_actions.size()) + " entries, expected " +
                        Str(n * c.action_dim));
    }
    for (std::size_t i = 0; i < c.continuous_actions.size(); ++i) {
      const float a = c.continuous_actions[i];
      if (!std::isfinite(a) || a < -limits.max_abs_action || a > limits.max_abs_action) {
        char range[64];
        std::snprintf(range, sizeof range, ", expected [-%g, %g]", limits.max_abs_action,
                      limits.max_abs_action);
        return Reject(R::kActionRange, reason,
                      "continuous_actions[" + Str(i) + "] = " + std::to_string(a) + range);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(c.rewards[i]) || std::fabs(c.rewards[i]) > limits.max_abs_reward) {
      return Reject(R::kNonFinite, reason, "rewards[" + Str(i) + "] = " + std::to_string(c.rewards[i]));
    }
    if (!std::isfinite(c.errors[i])) {
      return Reject(R::kNonFinite, reason, "errors[" + Str(i) + "] = " + std::to_string(c.errors[i]));
    }
  }
  return Status::Ok();
}

Status ValidateSampleRequest(const SampleRequest& r, std::uint32_t max_batch) {
  if (r.batch_size == 0 || r.batch_size > max_batch) {
    return InvalidArgumentError("sample request " + std::to_string(r.request_id) + ": batch_size " +
                                std::to_string(r.batch_size) + ", expected 1.." + std::to_string(max_batch));
  }
  return Status::Ok();
}

Status ValidateSampleBatch(const SampleBatch& b, int expected_action_dim) {
  const std::size_t n = b.batch_size;
  auto bad = [&](const std::string& field, std::size_t got, std::size_t want) {
    return InvalidArgumentError("sample reply " + std::to_string(b.request_id) + ": " + field + ": " +
                                Str(got) + " entries, expected " + Str(want));
  };
  if (n == 0) return InvalidArgumentError("sample reply " + std::to_string(b.request_id) + ": empty batch");
  if (expected_action_dim >= 0 && b.action_dim != static_cast<std::uint32_t>(expected_action_dim)) {
    return InvalidArgumentError("sample reply " + std::to_string(b.request_id) + ": action_dim " +
                                std::to_string(b.action_dim) + ", expected " + std::to_string(expected_action_dim));
  }
  if (b.obs.size() != n * kFrameBytes) return bad("obs", b.obs.size(), n * kFrameBytes);
  if (b.next_obs.size() != n * kFrameBytes) return bad("next_obs", b.next_obs.size(), n * kFrameBytes);
  if (b.action_dim == 0 && b.actions.size() != n) return bad("actions", b.actions.size(), n);
  if (b.continuous_actions.size() != n * b.action_dim) {
    return bad("continuous_actions", b.continuous_actions.size(), n * b.action_dim);
  }
  if (b.rewards.size() != n) return bad("rewards", b.rewards.size(), n);
  if (b.terminals.size() != n) return bad("terminals", b.terminals.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(b.rewards[i])) {
      return InvalidArgumentError("sample reply " + std::to_string(b.request_id) + ": rewards[" + Str(i) +
                                  "] is not finite");
    }
  }
  // One non-finite action would turn every weight of a DDPG learner into NaN at its next
  // update (the critic reads the action); the replay only stores finite ones.
  for (std::size_t i = 0; i < b.continuous_actions.size(); ++i) {
    if (!std::isfinite(b.continuous_actions[i])) {
      return InvalidArgumentError("sample reply " + std::to_string(b.request_id) + ": continuous_actions[" +
                                  Str(i) + "] is not finite");
    }
  }
  return Status::Ok();
}

Status ValidateWeights(const Weights& w, std::uint64_t expected_architecture_hash,
                       std::size_t max_payload_bytes) {
  const std::string what = "weights version " + std::to_string(w.version);
  if (w.payload.empty()) return InvalidArgumentError(what + ": empty payload");
  if (w.payload.size() > max_payload_bytes) {
    return InvalidArgumentError(what + ": payload of " + Str(w.payload.size()) + " bytes exceeds " +
                                Str(max_payload_bytes));
  }
  if (expected_architecture_hash != 0 && w.architecture_hash != expected_architecture_hash) {
    return InvalidArgumentError(what + ": architecture hash " + std::to_string(w.architecture_hash) +
                                " is not the expected " + std::to_string(expected_architecture_hash));
  }
  const std::uint64_t sum = PayloadChecksum(w.payload.data(), w.payload.size());
  if (sum != w.checksum) {
    return InvalidArgumentError(what + ": checksum mismatch (payload corrupt)");
  }
  return Status::Ok();
}

Status ValidateRoleStats(const RoleStats& s) {
  if (s.role.empty()) return InvalidArgumentError("stats: empty role");
  for (const auto& [name, value] : s.values) {
    if (name.empty()) return InvalidArgumentError("stats " + s.role + ": empty value name");
    if (!std::isfinite(value)) {
      return InvalidArgumentError("stats " + s.role + ": " + name + " is not finite");
    }
  }
  return Status::Ok();
}

Status ValidateControl(const ControlMessage& c) {
  if (c.command != ControlCommand::kStop) {
    return InvalidArgumentError("control: command " + std::to_string(static_cast<std::uint32_t>(c.command)) +
                                " is not a known command (1 = stop)");
  }
  if (c.reason.size() > kMaxControlReasonBytes) {
    return InvalidArgumentError("control: reason of " + std::to_string(c.reason.size()) + " bytes (at most " +
                                std::to_string(kMaxControlReasonBytes) + ")");
  }
  return Status::Ok();
}

}  // namespace camrl::transport
