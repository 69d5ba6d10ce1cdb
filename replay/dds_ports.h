// The replay server's ports over DDS (replay_ports.h): chunks from the "camrl_chunk" reader,
// sample requests and replies on their two topics, the flow state on "camrl_flow", stats on
// the stats topic and the stop from the control topic, all in the experiment's partition.
#ifndef CAMRL_REPLAY_DDS_PORTS_H_
#define CAMRL_REPLAY_DDS_PORTS_H_

#include <memory>

#include "common/status.h"
#include "common/transport/participant.h"
#include "replay/replay_ports.h"

namespace camrl::replay {

class DdsReplayPorts {
 public:
  // Creates the writers and readers; delivery starts when the server starts each port.
  static StatusOr<std::unique_ptr<DdsReplayPorts>> Create(const transport::Participant& participant);
  ~DdsReplayPorts();

  ReplayPorts ports();

  struct Impl;

 private:
  explicit DdsReplayPorts(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_DDS_PORTS_H_
