// The actor loop's ports over DDS (actor_ports.h): chunks on "camrl_chunk", weights,
// the replay's flow state, stats in and out, and the control topic's stop, all in the
// experiment's partition.
#ifndef CAMRL_ACTOR_DDS_PORTS_H_
#define CAMRL_ACTOR_DDS_PORTS_H_

#include <cstdint>
#include <memory>

#include "actor/actor_ports.h"
#include "common/status.h"
#include "common/transport/participant.h"

namespace camrl::actor {

class DdsActorPorts {
 public:
  // Weights whose architecture hash is not `architecture_hash` are rejected (0 = any).
  static StatusOr<std::unique_ptr<DdsActorPorts>> Create(const transport::Participant& participant,
                                                         std::uint32_t actor_id,
                                                         std::uint64_t architecture_hash);
  ~DdsActorPorts();

  ActorPorts ports();

  struct Impl;

 private:
  explicit DdsActorPorts(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::actor

#endif  // CAMRL_ACTOR_DDS_PORTS_H_
