// The plain C++ messages that travel between camrl's roles. These are what learner, actor
// and replay code use; only common/transport converts them to and from the DDS wire types
// (idl/camrl.idl), so nothing outside it sees DDS. This header and validate.h have no DDS
// dependency (library camrl_messages).
//
// Frames are kFrameBytes (64x64x3 uint8 BGR HWC, common/frame.h) each, concatenated.
#ifndef CAMRL_COMMON_MESSAGES_MESSAGES_H_
#define CAMRL_COMMON_MESSAGES_MESSAGES_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/frame.h"
#include "common/messages/stats_schema.h"

namespace camrl::transport {

// actor -> replay: num_steps() consecutive transitions of ONE environment copy inside ONE
// episode (a chunk never spans an episode boundary; it is shorter than K when the episode
// ends first). Frame i is the observation before step i and frame i + 1 the one after, so
// a chunk of n steps carries n + 1 frames and each frame is sent once.
struct TrajectoryChunk {
  std::uint32_t actor_id = 0;
  std::uint32_t env_index = 0;       // environment copy inside the actor
  std::uint64_t episode_id = 0;      // per (actor, env) episode counter
  std::uint64_t sequence = 0;        // per-actor chunk number 0, 1, 2, ... (ChunkWriter sets it)
  std::uint64_t policy_version = 0;  // weights version that chose the actions
  std::uint32_t first_step = 0;      // step index of step 0 inside its episode
  bool episode_end = false;          // the last transition ends the episode
  std::uint32_t action_dim = 0;      // 0 = discrete (actions); else continuous, e.g. 3
  std::vector<std::uint8_t> frames;  // (num_steps() + 1) * kFrameBytes
  std::vector<std::int32_t> actions;            // num_steps() entries when discrete
  std::vector<float> continuous_actions;        // num_steps() * action_dim when continuous
  std::vector<float> rewards;                   // num_steps()
  std::vector<float> errors;                    // num_steps(): env error after each action
  std::vector<std::uint8_t> terminals;          // num_steps(): 1 = true terminal (no bootstrap)

  int num_steps() const { return static_cast<int>(rewards.size()); }
  const std::uint8_t* frame(int i) const { return frames.data() + std::size_t(i) * kFrameBytes; }
};

// learner -> replay.
struct SampleRequest {
  std::uint32_t learner_id = 0;
  std::uint64_t request_id = 0;
  std::uint32_t batch_size = 0;
};

// replay -> learner: batch_size transitions drawn uniformly from the replay table.
struct SampleBatch {
  std::uint32_t learner_id = 0;
  std::uint64_t request_id = 0;
  std::uint32_t batch_size = 0;
  std::uint32_t action_dim = 0;          // 0 = discrete
  std::uint64_t replay_size = 0;         // transitions stored when the batch was drawn
  std::uint64_t inserted_total = 0;      // transitions ever inserted into the replay
  std::vector<std::uint8_t> obs;         // batch_size * kFrameBytes
  std::vector<std::uint8_t> next_obs;    // batch_size * kFrameBytes
  std::vector<std::int32_t> actions;     // batch_size when discrete
  std::vector<float> continuous_actions; // batch_size * action_dim when continuous
  std::vector<float> rewards;            // batch_size
  std::vector<std::uint8_t> terminals;   // batch_size: 1 = terminal (target = reward)

  // Sizes every vector for `batch` transitions of `action_dim` (0 = discrete).
  void Resize(std::uint32_t batch, std::uint32_t action_dim);
};

// learner -> actors: the newest network weights.
// A learner's weights versions carry its life in the run directory (its starts there,
// learner.lives) above this bit: version = (life - 1) << kWeightsLifeShift, plus one per
// publication. So a restarted learner's versions exceed every earlier life's, and an actor
// can tell that the learner restarted.
inline constexpr int kWeightsLifeShift = 32;

struct Weights {
  std::uint64_t version = 0;            // strictly increasing per learner
  std::uint64_t learner_step = 0;       // updates done when published
  std::uint64_t architecture_hash = 0;  // 64-bit hash of the architecture signature
  std::uint64_t checksum = 0;           // PayloadChecksum(payload); WeightsPublisher fills it in
  std::vector<std::uint8_t> payload;    // serialised checkpoint protobuf (weights subset)
};

// Every role -> monitors: counters and gauges by name.
struct RoleStats {
  std::string role;          // "replay", "learner", "actor", ...
  std::uint32_t id = 0;
  std::uint64_t time_ns = 0; // publisher's steady clock (StatsPublisher fills it in)
  std::vector<std::pair<std::string, double>> values;

  // The value named `name`, or `fallback` when absent.
  double Get(const std::string& name, double fallback = 0.0) const;
  // The same by the schema's constant (stats_schema.h): how every reader asks.
  double Get(const stats::Stat& stat, double fallback = 0.0) const { return Get(std::string(stat.name), fallback); }
};

// replay -> actors: the replay's admission state (flow_channel.h says why).
struct FlowState {
  std::uint64_t sequence = 0;        // the publisher sets it: 0, 1, 2, ...
  bool accepting = true;             // actors may write chunks
  std::uint64_t inserted_total = 0;  // transitions ever inserted into the table
  std::uint32_t staged_chunks = 0;   // validated chunks waiting to be inserted
  std::uint32_t staging_capacity = 0;
  std::uint64_t issued_ns = 0;       // the publisher sets it (steady clock)
};

enum class ControlCommand : std::uint32_t { kStop = 1 };

struct ControlMessage {
  ControlCommand command = ControlCommand::kStop;
  std::uint64_t issued_ns = 0;
  std::string reason;
};

// FNV-1a 64-bit hash, byte by byte (reference definition; ~1 GB/s).
std::uint64_t Fnv1a64(const std::uint8_t* data, std::size_t size);

// The Weights checksum: FNV-1a-style over 8-byte little-endian words in 4 interleaved
// lanes (tail bytes into lane 0), lanes folded with FNV-1a; the size is mixed in. ~10x
// faster than Fnv1a64, so checking a 1.2 MB payload on every subscriber costs ~0.1 ms.
std::uint64_t PayloadChecksum(const std::uint8_t* data, std::size_t size);

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_MESSAGES_MESSAGES_H_
