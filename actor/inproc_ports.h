// The actor loop's ports over the in-process hub (common/transport/inproc_hub.h): an actor
// as a thread of `camrl run --in-process`, or of a test.
#ifndef CAMRL_ACTOR_INPROC_PORTS_H_
#define CAMRL_ACTOR_INPROC_PORTS_H_

#include <cstdint>
#include <memory>

#include "actor/actor_ports.h"
#include "common/transport/inproc_hub.h"

namespace camrl::actor {

class InprocActorPorts {
 public:
  // Weights whose architecture hash is not `architecture_hash` are rejected (0 = any).
  // Attaches a chunk writer to the hub until destroyed. `hub` must outlive this.
  InprocActorPorts(transport::InprocHub* hub, std::uint32_t actor_id, std::uint64_t architecture_hash);
  ~InprocActorPorts();

  ActorPorts ports();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::actor

#endif  // CAMRL_ACTOR_INPROC_PORTS_H_
