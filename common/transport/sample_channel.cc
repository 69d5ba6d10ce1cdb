#include "common/transport/sample_channel.h"

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <utility>

#include "common/messages/validate.h"
#include "common/transport/participant_impl.h"
#include "common/transport/take.h"
#include "common/transport/wire_convert.h"

namespace camrl::transport {
namespace {

constexpr const char* kRequestTopic = "camrl_sample_request";
constexpr const char* kReplyTopic = "camrl_sample_reply";
constexpr int kReplyHistory = 8;      // replies (~0.8 MB each at batch 32) buffered per side
constexpr int kRequestHistory = 256;  // requests buffered per side

using Clock = std::chrono::steady_clock;

// Writes a sample, retrying while the reader pushes back. Requests and replies are keyed by
// the learner alone (camrl.idl), so each side has one instance per learner for the whole
// run; nothing is unregistered per sample.
template <typename Wire>
Status WriteOnce(dds_entity_t writer, const Wire& wire, const std::atomic<bool>* stop, const char* what) {
  for (;;) {
    const dds_return_t rc = dds_write(writer, &wire);
    if (rc == DDS_RETCODE_OK) break;
    if (rc != DDS_RETCODE_TIMEOUT) return DdsStatus(rc, what);
    if (stop && stop->load()) return CancelledError(std::string(what) + ": cancelled");
  }
  return Status::Ok();
}

// In [2^32, 2^62): far from the ids of any earlier life of the same learner (2^32 requests
// is years of updates), and 2^62 leaves room to count up without wrapping.
std::uint64_t RandomFirstRequestId() {
  std::random_device device;
  std::uint64_t bits = (std::uint64_t{device()} << 32) ^ device() ^
                       static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
  return (std::uint64_t{1} << 32) + bits % ((std::uint64_t{1} << 62) - (std::uint64_t{1} << 32));
}


// One of the two topics, with the history each side buffers of it.
struct SampleTopic {
  const dds_topic_descriptor_t* desc;
  const char* name;
  int history;
};
const SampleTopic kRequests{&camrl_wire_SampleRequest_desc, kRequestTopic, kRequestHistory};
const SampleTopic kReplies{&camrl_wire_SampleReply_desc, kReplyTopic, kReplyHistory};

// Each side's endpoints: a writer of `out` and a reader of `in` (reliable, keep-all up to the
// topic's history, writes blocking up to 1 s), then `loop` calling on_data as `in` delivers.
Status OpenEndpoints(Participant::Impl* participant, const SampleTopic& out, Entity* writer, const SampleTopic& in,
                     Entity* reader, ReaderLoop* loop, std::function<void()> on_data) {
  Qos wq = ReliableKeepAllQos(std::chrono::milliseconds(1000), out.history);
  CAMRL_ASSIGN_OR_RETURN(*writer, participant->CreateWriter(out.desc, out.name, wq.get()));
  Qos rq = ReliableKeepAllQos(std::chrono::milliseconds(1000), in.history);
  CAMRL_ASSIGN_OR_RETURN(*reader, participant->CreateReader(in.desc, in.name, rq.get()));
  return loop->Start(participant->participant.get(), reader->get(), std::move(on_data));
}

}  // namespace

// ---- SampleClient ----

struct SampleClient::Impl {
  std::shared_ptr<Participant::Impl> participant;
  SampleClientOptions options;
  Entity request_writer;
  Entity reply_reader;
  ReaderLoop loop;
  std::uint64_t next_request_id = 1;  // Next() caller only; set by Create

  std::mutex mu;
  std::condition_variable cv;
  std::map<std::uint64_t, Clock::time_point> outstanding;  // guarded by mu
  std::deque<SampleBatch> ready;                           // guarded by mu
  Counters counters;                                       // guarded by mu
  std::vector<SampleBatch> taken;                          // reader thread only

  void OnData() {
    taken.clear();
    TakeInto<camrl_wire_SampleReply>(
        reply_reader.get(), 2, [](const camrl_wire_SampleReply& w, SampleBatch* b) { FromWire(w, b); }, &taken);
    std::lock_guard<std::mutex> lock(mu);
    for (auto& b : taken) {
      if (b.learner_id != options.learner_id) continue;  // another learner's reply
      auto it = outstanding.find(b.request_id);
      if (it == outstanding.end()) {
        ++counters.replies_rejected;
        counters.last_rejection = "reply to request " + std::to_string(b.request_id) +
                                  ", which is not outstanding (answered already, or never sent)";
        continue;
      }
      if (Status s = ValidateSampleBatch(b, options.expected_action_dim); !s.ok()) {
        ++counters.replies_rejected;
        counters.last_rejection = s.message();
        continue;
      }
      outstanding.erase(it);
      ++counters.replies_received;
      ready.push_back(std::move(b));
    }
    cv.notify_all();
  }

  Status Send(std::uint64_t id) {
    camrl_wire_SampleRequest wire;
    SampleRequest request{options.learner_id, id, options.batch_size};
    ToWire(request, &wire);
    return WriteOnce(request_writer.get(), wire, nullptr, "send sample request");
  }
};

SampleClient::SampleClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SampleClient::~SampleClient() { impl_->loop.Stop(); }

StatusOr<std::unique_ptr<SampleClient>> SampleClient::Create(const Participant& participant,
                                                             const SampleClientOptions& options) {
  if (options.in_flight < 1) return InvalidArgumentError("sample client: in_flight must be >= 1");
  if (options.batch_size < 1) return InvalidArgumentError("sample client: batch_size must be >= 1");
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  impl->options = options;
  impl->next_request_id = RandomFirstRequestId();
  Impl* raw = impl.get();
  CAMRL_RETURN_IF_ERROR(OpenEndpoints(impl->participant.get(), kRequests, &impl->request_writer, kReplies,
                                      &impl->reply_reader, &impl->loop, [raw] { raw->OnData(); }));
  return std::unique_ptr<SampleClient>(new SampleClient(std::move(impl)));
}

Status SampleClient::WaitForServer(std::chrono::milliseconds timeout) {
  const dds_entity_t w = impl_->request_writer.get(), r = impl_->reply_reader.get();
  if (WaitUntil([w, r] { return MatchedReaders(w) > 0 && MatchedWriters(r) > 0; }, timeout)) return Status::Ok();
  return DeadlineExceededError("no replay service answered in experiment '" + impl_->participant->experiment +
                               "' on DDS domain " + std::to_string(impl_->participant->domain_id) + " within " +
                               std::to_string(timeout.count()) + " ms (is `camrl replay` running?)");
}

Status SampleClient::Next(SampleBatch* batch, std::chrono::milliseconds timeout,
                          const std::atomic<bool>* cancel) {
  Impl& s = *impl_;
  const auto start = Clock::now();
  const auto deadline = start + timeout;
  std::unique_lock<std::mutex> lock(s.mu);
  for (;;) {
    // Top up, and resend requests that went unanswered for too long.
    std::vector<std::uint64_t> to_send;
    while (static_cast<int>(s.outstanding.size() + s.ready.size() + to_send.size()) < s.options.in_flight) {
      to_send.push_back(s.next_request_id++);
    }
    const auto now = Clock::now();
    std::vector<std::uint64_t> to_resend;
    for (auto& [id, sent] : s.outstanding) {
      if (now - sent >= s.options.resend_after) {
        to_resend.push_back(id);
        sent = now;
      }
    }
    for (std::uint64_t id : to_send) s.outstanding[id] = now;
    s.counters.requests_sent += to_send.size();
    s.counters.requests_resent += to_resend.size();
    if (!to_send.empty() || !to_resend.empty()) {
      lock.unlock();
      for (std::uint64_t id : to_send) CAMRL_RETURN_IF_ERROR(s.Send(id));
      for (std::uint64_t id : to_resend) CAMRL_RETURN_IF_ERROR(s.Send(id));
      lock.lock();
    }
    if (!s.ready.empty()) {
      *batch = std::move(s.ready.front());
      s.ready.pop_front();
      s.counters.wait_ns += static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
      // Keep the pipeline full right away rather than at the next call.
      const std::uint64_t id = s.next_request_id++;
      s.outstanding[id] = Clock::now();
      ++s.counters.requests_sent;
      lock.unlock();
      return s.Send(id);
    }
    if (cancel && cancel->load()) return CancelledError("waiting for a sample batch: cancelled");
    if (Clock::now() >= deadline) {
      return DeadlineExceededError("no sample batch from the replay within " + std::to_string(timeout.count()) +
                                   " ms");
    }
    s.cv.wait_until(lock, std::min(deadline, Clock::now() + std::chrono::milliseconds(50)));
  }
}

SampleClient::Counters SampleClient::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->counters;
}

// ---- SampleServer ----

struct SampleServer::Impl {
  std::shared_ptr<Participant::Impl> participant;
  SampleServerOptions options;
  Handler handler;
  Entity request_reader;
  Entity reply_writer;
  ReaderLoop loop;
  std::atomic<std::uint64_t> requests{0}, rejected{0}, replies{0}, failures{0}, duplicates{0};
  std::vector<SampleRequest> taken;  // reader thread only
  SampleBatch reply;                 // reader thread only: buffers reused across replies
  // Answered (learner_id, request_id) pairs, oldest first; reader thread only.
  std::set<std::pair<std::uint32_t, std::uint64_t>> answered;
  std::deque<std::pair<std::uint32_t, std::uint64_t>> answered_order;

  void RememberAnswered(const SampleRequest& r) {
    if (options.answered_memory == 0) return;
    const auto key = std::make_pair(r.learner_id, r.request_id);
    if (!answered.insert(key).second) return;
    answered_order.push_back(key);
    if (answered_order.size() > options.answered_memory) {
      answered.erase(answered_order.front());
      answered_order.pop_front();
    }
  }

  void OnData() {
    taken.clear();
    TakeInto<camrl_wire_SampleRequest>(
        request_reader.get(), 16, [](const camrl_wire_SampleRequest& w, SampleRequest* r) { FromWire(w, r); },
        &taken);
    for (const SampleRequest& r : taken) {
      if (loop.stopping()) return;
      requests.fetch_add(1);
      if (!ValidateSampleRequest(r, options.max_batch).ok()) {
        rejected.fetch_add(1);
        continue;
      }
      if (answered.count({r.learner_id, r.request_id}) != 0) {
        duplicates.fetch_add(1);
        continue;
      }
      if (!handler(r, &reply).ok()) {
        failures.fetch_add(1);
        continue;
      }
      reply.learner_id = r.learner_id;
      reply.request_id = r.request_id;
      camrl_wire_SampleReply wire;
      ToWire(reply, &wire);
      if (WriteOnce(reply_writer.get(), wire, loop.stop_flag(), "send sample reply").ok()) {
        replies.fetch_add(1);
        RememberAnswered(r);
      } else {
        failures.fetch_add(1);
      }
    }
  }
};

SampleServer::SampleServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SampleServer::~SampleServer() { impl_->loop.Stop(); }

StatusOr<std::unique_ptr<SampleServer>> SampleServer::Create(const Participant& participant,
                                                             const SampleServerOptions& options,
                                                             Handler handler) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant.impl();
  impl->options = options;
  impl->handler = std::move(handler);
  Impl* raw = impl.get();
  CAMRL_RETURN_IF_ERROR(OpenEndpoints(impl->participant.get(), kReplies, &impl->reply_writer, kRequests,
                                      &impl->request_reader, &impl->loop, [raw] { raw->OnData(); }));
  return std::unique_ptr<SampleServer>(new SampleServer(std::move(impl)));
}

SampleServer::Counters SampleServer::counters() const {
  Counters c;
  c.requests = impl_->requests.load();
  c.rejected = impl_->rejected.load();
  c.replies = impl_->replies.load();
  c.handler_failures = impl_->failures.load();
  c.duplicates = impl_->duplicates.load();
  return c;
}

}  // namespace camrl::transport
