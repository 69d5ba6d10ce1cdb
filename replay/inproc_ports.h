// The replay server's ports over the in-process hub (common/transport/inproc_hub.h): the
// replay as a thread of `camrl run --in-process`, or of a test.
#ifndef CAMRL_REPLAY_INPROC_PORTS_H_
#define CAMRL_REPLAY_INPROC_PORTS_H_

#include <memory>

#include "common/transport/inproc_hub.h"
#include "replay/replay_ports.h"

namespace camrl::replay {

class InprocReplayPorts {
 public:
  // `hub` must outlive this.
  explicit InprocReplayPorts(transport::InprocHub* hub);
  ~InprocReplayPorts();  // stops delivery

  ReplayPorts ports();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_INPROC_PORTS_H_
