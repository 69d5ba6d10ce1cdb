// The learner service's transport: the replay over DDS as a BatchSource, and weights,
// stats and control over DDS as a ServiceLink (common/transport).
#ifndef CAMRL_LEARNER_DDS_LINK_H_
#define CAMRL_LEARNER_DDS_LINK_H_

#include <memory>

#include "common/transport/control_channel.h"
#include "common/transport/participant.h"
#include "common/transport/sample_channel.h"
#include "common/transport/stats_channel.h"
#include "common/transport/weights_channel.h"
#include "learner/learner_service.h"

namespace camrl::learner {

// Samples from the replay service. Waits for the replay to be matched before the first
// request (a request sent earlier would be lost), then keeps options.in_flight requests
// outstanding.
class DdsBatchSource final : public BatchSource {
 public:
  static StatusOr<std::unique_ptr<DdsBatchSource>> Create(
      const transport::Participant& participant, const transport::SampleClientOptions& options);

  Status Next(transport::SampleBatch* batch, std::chrono::milliseconds timeout,
              const std::atomic<bool>* cancel) override;
  StatValues Counters() const override;

 private:
  explicit DdsBatchSource(std::unique_ptr<transport::SampleClient> client)
      : client_(std::move(client)) {}
  std::unique_ptr<transport::SampleClient> client_;
  bool server_matched_ = false;
  std::uint64_t warned_rejected_ = 0;  // replies_rejected when last looked at
};

class DdsServiceLink final : public ServiceLink {
 public:
  // Stats are published as role "learner" with `learner_id`.
  static StatusOr<std::unique_ptr<DdsServiceLink>> Create(const transport::Participant& participant,
                                                          std::uint32_t learner_id);

  Status PublishWeights(transport::Weights* weights) override;
  Status PublishStats(const StatValues& values) override;
  bool stop_requested() const override;
  Status RequestStop(const std::string& reason) override;

  transport::ControlChannel& control() { return *control_; }

 private:
  DdsServiceLink() = default;
  std::unique_ptr<transport::WeightsPublisher> weights_;
  std::unique_ptr<transport::StatsPublisher> stats_;
  std::unique_ptr<transport::ControlChannel> control_;
};

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_DDS_LINK_H_
