#include "common/transport/flow_channel.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <vector>

#include "common/transport/participant_impl.h"
#include "common/transport/take.h"
#include "common/transport/wire_convert.h"

namespace camrl::transport {
namespace {
constexpr const char* kTopic = "camrl_flow";
// WaitUntilAccepting re-checks matching and staleness at least this often.
constexpr std::chrono::milliseconds kRecheck{20};
using Clock = std::chrono::steady_clock;
}  // namespace

// ---- FlowPublisher ----

struct FlowPublisher::Impl {
  std::shared_ptr<Participant::Impl> participant;
  Entity writer;
  std::atomic<std::uint64_t> next_sequence{0};
};

FlowPublisher::FlowPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FlowPublisher::~FlowPublisher() = default;

StatusOr<std::unique_ptr<FlowPublisher>> FlowPublisher::Create(const Participant& participant) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  Qos qos = ReliableKeepLastQos(1, /*transient_local=*/true);
  CAMRL_ASSIGN_OR_RETURN(impl->writer, impl->participant->CreateWriter(&camrl_wire_FlowState_desc, kTopic, qos.get()));
  return std::unique_ptr<FlowPublisher>(new FlowPublisher(std::move(impl)));
}

Status FlowPublisher::Publish(FlowState state) {
  state.sequence = impl_->next_sequence.fetch_add(1);
  state.issued_ns = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
  camrl_wire_FlowState wire;
  ToWire(state, &wire);
  return DdsStatus(dds_write(impl_->writer.get(), &wire), "publish flow state");
}

std::uint64_t FlowPublisher::published() const { return impl_->next_sequence.load(); }

int FlowPublisher::matched_subscribers() const { return MatchedReaders(impl_->writer.get()); }

// ---- FlowSubscriber ----

struct FlowSubscriber::Impl {
  std::shared_ptr<Participant::Impl> participant;
  FlowSubscriberOptions options;
  Entity reader;
  ReaderLoop loop;
  mutable std::mutex mu;
  std::condition_variable cv;
  std::optional<FlowState> latest;  // guarded by mu
  Clock::time_point received_at;    // guarded by mu: local arrival time of `latest`
  Counters counters;                // guarded by mu
  std::vector<FlowState> taken;     // reader thread only

  void OnData() {
    taken.clear();
    const int n = TakeInto<camrl_wire_FlowState>(
        reader.get(), 16, [](const camrl_wire_FlowState& w, FlowState* s) { FromWire(w, s); }, &taken);
    if (n <= 0 || taken.empty()) return;  // only invalid samples (writer gone): nothing new
    std::lock_guard<std::mutex> lock(mu);
    counters.states_received += taken.size();
    // Arrival order is the publisher's order; a restarted replay counts from 0 again, so
    // the newest valid arrival wins, not the highest sequence.
    const FlowState* newest = nullptr;
    for (const FlowState& f : taken) {
      const Status st = ValidateFlowState(f);
      if (st.ok()) {
        newest = &f;
        continue;
      }
      if (counters.states_rejected++ == 0) {
        std::fprintf(stderr, "camrl: ignoring a flow state from a peer: %s (further ones are counted)\n",
                     st.message().c_str());
      }
    }
    if (newest == nullptr) return;
    latest = *newest;
    received_at = Clock::now();
    cv.notify_all();
  }

  // True when the actor may write now; counts a pass that overrides a "not accepting"
  // state. Caller holds mu.
  bool AcceptingLocked() {
    if (!latest || latest->accepting) return true;
    const bool bypass = (options.stale_after.count() > 0 && Clock::now() - received_at > options.stale_after) ||
                        MatchedWriters(reader.get()) == 0;
    if (bypass) ++counters.bypassed;
    return bypass;
  }
};

Status ValidateFlowState(const FlowState& f) {
  if (f.staging_capacity == 0) return InvalidArgumentError("flow: staging_capacity is 0");
  if (f.accepting && f.staged_chunks >= f.staging_capacity) {
    return InvalidArgumentError("flow: accepting with " + std::to_string(f.staged_chunks) + " of " +
                                std::to_string(f.staging_capacity) + " staging slots taken");
  }
  return Status::Ok();
}

FlowSubscriber::FlowSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FlowSubscriber::~FlowSubscriber() { impl_->loop.Stop(); }

StatusOr<std::unique_ptr<FlowSubscriber>> FlowSubscriber::Create(const Participant& participant,
                                                                 const FlowSubscriberOptions& options) {
  if (options.stale_after.count() < 0) return InvalidArgumentError("flow subscriber: negative stale_after");
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  impl->options = options;
  Qos qos = ReliableKeepLastQos(1, /*transient_local=*/true);
  CAMRL_ASSIGN_OR_RETURN(impl->reader, impl->participant->CreateReader(&camrl_wire_FlowState_desc, kTopic, qos.get()));
  Impl* raw = impl.get();
  CAMRL_RETURN_IF_ERROR(
      impl->loop.Start(impl->participant->participant.get(), impl->reader.get(), [raw] { raw->OnData(); }));
  return std::unique_ptr<FlowSubscriber>(new FlowSubscriber(std::move(impl)));
}

bool FlowSubscriber::WaitUntilAccepting(std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  std::unique_lock<std::mutex> lock(s.mu);
  if (s.AcceptingLocked()) return true;
  const auto start = Clock::now();
  const auto deadline = start + timeout;
  bool ok = false;
  for (;;) {
    const auto now = Clock::now();
    if (now >= deadline) break;
    const auto slice = std::min<Clock::duration>(deadline - now, kRecheck);
    s.cv.wait_for(lock, slice);
    if (s.AcceptingLocked()) {
      ok = true;
      break;
    }
  }
  ++s.counters.waits;
  if (!ok) ++s.counters.timeouts;
  s.counters.blocked_ns += static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
  return ok;
}

std::optional<FlowState> FlowSubscriber::Latest() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->latest;
}

FlowSubscriber::Counters FlowSubscriber::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->counters;
}

}  // namespace camrl::transport
