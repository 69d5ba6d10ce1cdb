#include "replay/replay_service.h"

#include <cstdio>

#include "common/config/config.h"
#include "common/transport/participant.h"
#include "replay/dds_ports.h"

namespace camrl::replay {

ReplayService::~ReplayService() {
  server_.reset();  // stops using the ports before they go
  ports_.reset();
}

StatusOr<std::unique_ptr<ReplayService>> ReplayService::Create(const ExperimentConfig& config,
                                                               const ReplayServiceOptions& options) {
  CAMRL_RETURN_IF_ERROR(config::Validate(config, /*require_data=*/false));
  std::unique_ptr<ReplayService> s(new ReplayService());
  s->config_ = config;
  CAMRL_ASSIGN_OR_RETURN(transport::Participant p, transport::Participant::Create(config.domain_id(), config.name()));
  CAMRL_ASSIGN_OR_RETURN(s->ports_, DdsReplayPorts::Create(p));
  CAMRL_ASSIGN_OR_RETURN(s->server_, ReplayServer::Create(config, options, s->ports_->ports()));
  return s;
}

Status ReplayService::Run(const std::atomic<bool>* stop) {
  std::printf("camrl replay: serving experiment '%s' on DDS domain %u (capacity %u, min size %u, "
              "samples/insert %g)\n",
              config_.name().c_str(), config_.domain_id(), config_.replay().capacity(),
              config_.replay().min_size_to_sample(), config_.replay().samples_per_insert());
  std::fflush(stdout);
  return server_->Run(stop);
}

StatValues ReplayService::Stats() const { return server_->Stats(); }

}  // namespace camrl::replay
