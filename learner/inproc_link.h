// The learner service's transport over the in-process hub (common/transport/inproc_hub.h):
// the replay as a BatchSource, weights, stats and the stop as a ServiceLink. The learner
// as a thread of `camrl run --in-process`, or of a test.
#ifndef CAMRL_LEARNER_INPROC_LINK_H_
#define CAMRL_LEARNER_INPROC_LINK_H_

#include <cstdint>

#include "common/transport/inproc_hub.h"
#include "learner/learner_service.h"

namespace camrl::learner {

// Keeps `in_flight` requests outstanding (learner.requests_in_flight), as the DDS client
// does, so the replay sees the same requests in the same order.
class InprocBatchSource final : public BatchSource {
 public:
  // expected_action_dim: 0 discrete, 3 continuous (-1 any); a reply without it is refused.
  InprocBatchSource(transport::InprocHub* hub, std::uint32_t learner_id, std::uint32_t batch_size, int in_flight,
                    int expected_action_dim);

  Status Next(transport::SampleBatch* batch, std::chrono::milliseconds timeout,
              const std::atomic<bool>* cancel) override;
  StatValues Counters() const override;

 private:
  transport::InprocHub* hub_;
  std::uint32_t learner_id_, batch_size_;
  int in_flight_, expected_action_dim_;
  int outstanding_ = 0;
  std::uint64_t next_request_ = 1;
  std::uint64_t requests_sent_ = 0, replies_received_ = 0, replies_rejected_ = 0, wait_ns_ = 0;
};

class InprocServiceLink final : public ServiceLink {
 public:
  InprocServiceLink(transport::InprocHub* hub, std::uint32_t learner_id) : hub_(hub), learner_id_(learner_id) {}

  Status PublishWeights(transport::Weights* weights) override;
  Status PublishStats(const StatValues& values) override;
  bool stop_requested() const override;
  Status RequestStop(const std::string& reason) override;

 private:
  transport::InprocHub* hub_;
  std::uint32_t learner_id_;
};

}  // namespace camrl::learner

#endif  // CAMRL_LEARNER_INPROC_LINK_H_
