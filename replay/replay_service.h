// ReplayService: the process behind `camrl replay`: the replay server (replay_server.h,
// where the staging, inserter, flow admission and drain at stop live) wired to DDS
// (dds_ports.h) in domain config.domain_id(), partition config.name().
#ifndef CAMRL_REPLAY_REPLAY_SERVICE_H_
#define CAMRL_REPLAY_REPLAY_SERVICE_H_

#include <atomic>
#include <memory>

#include "common/status.h"
#include "idl/config.pb.h"
#include "replay/replay_server.h"

namespace camrl::replay {

using ReplayServiceOptions = ReplayServerOptions;

class DdsReplayPorts;

class ReplayService {
 public:
  // Joins the DDS domain, creates the channels and starts the server.
  static StatusOr<std::unique_ptr<ReplayService>> Create(const ExperimentConfig& config,
                                                         const ReplayServiceOptions& options = {});
  ~ReplayService();

  // ReplayServer::Run, after a line saying where it serves.
  Status Run(const std::atomic<bool>* stop);

  // ReplayServer::Stats.
  StatValues Stats() const;

 private:
  ReplayService() = default;
  ExperimentConfig config_;
  std::unique_ptr<DdsReplayPorts> ports_;  // outlives server_
  std::unique_ptr<ReplayServer> server_;
};

}  // namespace camrl::replay

#endif  // CAMRL_REPLAY_REPLAY_SERVICE_H_
