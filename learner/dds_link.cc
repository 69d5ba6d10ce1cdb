#include "learner/dds_link.h"

#include <cstdio>

#include "common/messages/stats_schema.h"

namespace camrl::learner {

StatusOr<std::unique_ptr<DdsBatchSource>> DdsBatchSource::Create(
    const transport::Participant& participant, const transport::SampleClientOptions& options) {
  CAMRL_ASSIGN_OR_RETURN(std::unique_ptr<transport::SampleClient> client,
                         transport::SampleClient::Create(participant, options));
  return std::unique_ptr<DdsBatchSource>(new DdsBatchSource(std::move(client)));
}

Status DdsBatchSource::Next(transport::SampleBatch* batch, std::chrono::milliseconds timeout,
                            const std::atomic<bool>* cancel) {
  if (!server_matched_) {
    Status s = client_->WaitForServer(timeout);
    if (s.code() == StatusCode::kDeadlineExceeded) {
      return DeadlineExceededError("no replay service matched yet (" + s.message() + ")");
    }
    CAMRL_RETURN_IF_ERROR(s);
    server_matched_ = true;
  }
  Status s = client_->Next(batch, timeout, cancel);
  const transport::SampleClient::Counters c = client_->counters();
  if (c.replies_rejected > warned_rejected_) {  // the first, then every 100th
    if (warned_rejected_ == 0 || c.replies_rejected / 100 > warned_rejected_ / 100) {
      std::fprintf(stderr, "camrl learner: warning: sample reply rejected (%llu so far): %s\n",
                   static_cast<unsigned long long>(c.replies_rejected), c.last_rejection.c_str());
    }
    warned_rejected_ = c.replies_rejected;
  }
  if (s.code() == StatusCode::kDeadlineExceeded) {
    return DeadlineExceededError(
        "the replay has not answered (filling up to replay.min_size_to_sample, or held by "
        "its rate limiter); requests sent " + std::to_string(c.requests_sent) + ", replies " +
        std::to_string(c.replies_received) + ", rejected " + std::to_string(c.replies_rejected) +
        (c.last_rejection.empty() ? "" : " (last: " + c.last_rejection + ")"));
  }
  return s;
}

StatValues DdsBatchSource::Counters() const {
  const transport::SampleClient::Counters c = client_->counters();
  return {{stats::learner::kWaitNs.name, static_cast<double>(c.wait_ns)},
          {stats::learner::kRequestsSent.name, static_cast<double>(c.requests_sent)},
          {stats::learner::kRequestsResent.name, static_cast<double>(c.requests_resent)},
          {stats::learner::kRepliesReceived.name, static_cast<double>(c.replies_received)},
          {stats::learner::kRepliesRejected.name, static_cast<double>(c.replies_rejected)}};
}

StatusOr<std::unique_ptr<DdsServiceLink>> DdsServiceLink::Create(
    const transport::Participant& participant, std::uint32_t learner_id) {
  std::unique_ptr<DdsServiceLink> link(new DdsServiceLink());
  CAMRL_ASSIGN_OR_RETURN(link->weights_, transport::WeightsPublisher::Create(participant));
  CAMRL_ASSIGN_OR_RETURN(link->stats_, transport::StatsPublisher::Create(participant, "learner", learner_id));
  CAMRL_ASSIGN_OR_RETURN(link->control_, transport::ControlChannel::Create(participant));
  return link;
}

Status DdsServiceLink::PublishWeights(transport::Weights* weights) {
  return weights_->Publish(weights);
}

Status DdsServiceLink::PublishStats(const StatValues& values) { return stats_->Publish(values); }

bool DdsServiceLink::stop_requested() const { return control_->stop_requested(); }

Status DdsServiceLink::RequestStop(const std::string& reason) {
  return control_->RequestStop(reason);
}

}  // namespace camrl::learner
