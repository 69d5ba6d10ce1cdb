#include "common/transport/dds_entity.h"

namespace camrl::transport {

Status DdsStatus(dds_return_t rc, const std::string& what) {
  if (rc >= 0) return Status::Ok();
  const std::string message = what + ": " + dds_strretcode(rc);
  switch (rc) {
    case DDS_RETCODE_TIMEOUT: return DeadlineExceededError(message);
    case DDS_RETCODE_BAD_PARAMETER: return InvalidArgumentError(message);
    case DDS_RETCODE_OUT_OF_RESOURCES: return ResourceExhaustedError(message);
    case DDS_RETCODE_PRECONDITION_NOT_MET: return FailedPreconditionError(message);
    default: return InternalError(message);
  }
}

void Entity::Reset() {
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

StatusOr<Entity> MakeEntity(dds_entity_t handle, const std::string& what) {
  if (handle < 0) return DdsStatus(handle, what);
  return Entity(handle);
}

Qos ReliableKeepAllQos(std::chrono::milliseconds max_blocking, int max_samples) {
  Qos q(dds_create_qos());
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(max_blocking.count()));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_resource_limits(q.get(), max_samples, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return q;
}

Qos ReliableKeepLastQos(int depth, bool transient_local) {
  Qos q(dds_create_qos());
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, depth);
  if (transient_local) dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  return q;
}

int MatchedReaders(dds_entity_t writer) {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(writer, &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

int MatchedWriters(dds_entity_t reader) {
  dds_subscription_matched_status_t st;
  if (dds_get_subscription_matched_status(reader, &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

bool WaitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

Status ReaderLoop::Start(dds_entity_t participant, dds_entity_t reader,
                         std::function<void()> on_data) {
  CAMRL_ASSIGN_OR_RETURN(waitset_, MakeEntity(dds_create_waitset(participant), "create waitset"));
  CAMRL_ASSIGN_OR_RETURN(read_condition_,
                         MakeEntity(dds_create_readcondition(reader, DDS_ANY_STATE), "create read condition"));
  CAMRL_ASSIGN_OR_RETURN(guard_, MakeEntity(dds_create_guardcondition(participant), "create guard condition"));
  CAMRL_RETURN_IF_ERROR(DdsStatus(dds_waitset_attach(waitset_.get(), read_condition_.get(), 1), "attach"));
  CAMRL_RETURN_IF_ERROR(DdsStatus(dds_waitset_attach(waitset_.get(), guard_.get(), 0), "attach"));
  thread_ = std::thread([this, on_data = std::move(on_data)] {
    dds_attach_t triggered[2];
    while (!stop_.load()) {
      const dds_return_t n = dds_waitset_wait(waitset_.get(), triggered, 2, DDS_SECS(1));
      if (stop_.load()) break;
      if (n < 0) break;  // entity deleted underneath: nothing sensible left to do
      bool data = false;
      for (dds_return_t i = 0; i < n; ++i) data |= (triggered[i] == 1);
      if (data) on_data();
    }
  });
  return Status::Ok();
}

void ReaderLoop::Stop() {
  stop_.store(true);
  if (guard_) dds_set_guardcondition(guard_.get(), true);
  if (thread_.joinable()) thread_.join();
  read_condition_.Reset();
  guard_.Reset();
  waitset_.Reset();
}

}  // namespace camrl::transport
