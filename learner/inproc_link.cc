#include "learner/inproc_link.h"

#include <algorithm>
#include <string>

#include "common/messages/stats_schema.h"
#include "common/messages/validate.h"

namespace camrl::learner {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

InprocBatchSource::InprocBatchSource(transport::InprocHub* hub, std::uint32_t learner_id, std::uint32_t batch_size,
                                     int in_flight, int expected_action_dim)
    : hub_(hub),
      learner_id_(learner_id),
      batch_size_(batch_size),
      in_flight_(std::max(1, in_flight)),
      expected_action_dim_(expected_action_dim) {}

Status InprocBatchSource::Next(transport::SampleBatch* batch, milliseconds timeout, const std::atomic<bool>* cancel) {
  while (outstanding_ < in_flight_) {
    transport::SampleRequest r;
    r.learner_id = learner_id_;
    r.request_id = next_request_;
    r.batch_size = batch_size_;
    if (!hub_->requests().TryPush(&r)) break;  // full or closed: sent on a later call
    ++next_request_;
    ++outstanding_;
    ++requests_sent_;
  }
  const auto start = Clock::now();
  const auto until = start + timeout;
  for (;;) {
    if (cancel != nullptr && cancel->load()) return CancelledError("cancelled while waiting for a batch");
    const auto left = std::chrono::duration_cast<milliseconds>(until - Clock::now());
    if (left.count() <= 0) break;
    const PopResult got = hub_->replies().PopFor(batch, std::min(left, milliseconds(50)));
    if (got == PopResult::kClosed) return CancelledError("the in-process replay is gone");
    if (got == PopResult::kTimeout) continue;
    wait_ns_ += static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
    --outstanding_;
    Status v = transport::ValidateSampleBatch(*batch, expected_action_dim_);
    if (!v.ok()) {
      ++replies_rejected_;
      return DeadlineExceededError("a sample reply was refused: " + v.message());  // the caller retries
    }
    ++replies_received_;
    return Status::Ok();
  }
  wait_ns_ += static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
  return DeadlineExceededError(
      "the replay has not answered (filling up to replay.min_size_to_sample, or held by its rate limiter); "
      "requests sent " + std::to_string(requests_sent_) + ", replies " + std::to_string(replies_received_));
}

StatValues InprocBatchSource::Counters() const {
  return {{stats::learner::kWaitNs.name, static_cast<double>(wait_ns_)},
          {stats::learner::kRequestsSent.name, static_cast<double>(requests_sent_)},
          {stats::learner::kRequestsResent.name, 0.0},
          {stats::learner::kRepliesReceived.name, static_cast<double>(replies_received_)},
          {stats::learner::kRepliesRejected.name, static_cast<double>(replies_rejected_)}};
}

Status InprocServiceLink::PublishWeights(transport::Weights* weights) {
  hub_->PublishWeights(weights);
  return Status::Ok();
}

Status InprocServiceLink::PublishStats(const StatValues& values) {
  hub_->PublishStats("learner", learner_id_, values);
  return Status::Ok();
}

bool InprocServiceLink::stop_requested() const { return hub_->stop_requested(); }

Status InprocServiceLink::RequestStop(const std::string& reason) {
  hub_->RequestStop(reason);
  return Status::Ok();
}

}  // namespace camrl::learner
