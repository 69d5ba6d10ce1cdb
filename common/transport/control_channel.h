// Control (topic "camrl_control"): RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1, so a process
// that joins after a stop was requested still sees it (as long as the requester lives).
// Every role creates one and polls stop_requested() in its main loop.
#ifndef CAMRL_COMMON_TRANSPORT_CONTROL_CHANNEL_H_
#define CAMRL_COMMON_TRANSPORT_CONTROL_CHANNEL_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "common/status.h"
#include "common/messages/messages.h"
#include "common/transport/participant.h"

namespace camrl::transport {

// Thread-safe. Owns a thread that watches for stop messages.
class ControlChannel {
 public:
  static StatusOr<std::unique_ptr<ControlChannel>> Create(const Participant& participant);
  ~ControlChannel();

  // Tells every process of the experiment to stop (including this one).
  Status RequestStop(const std::string& reason);

  bool stop_requested() const;
  // Blocks up to `timeout`; true if a stop was requested.
  bool WaitForStop(std::chrono::milliseconds timeout) const;
  std::string stop_reason() const;
  // Control messages that failed ValidateControl (unknown command, oversized reason):
  // ignored, the first one reported on stderr.
  std::uint64_t rejected() const;

  struct Impl;

 private:
  explicit ControlChannel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_CONTROL_CHANNEL_H_
