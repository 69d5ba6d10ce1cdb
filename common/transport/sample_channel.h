// Sampling, learner <-> replay: requests on topic "camrl_sample_request", replies on
// "camrl_sample_reply", both RELIABLE + KEEP_ALL and keyed by the learner id alone (the
// request id, which pairs a reply with its request, is a plain field: see camrl.idl).
// There is no DDS-RPC in Cyclone 0.10, so this is request/reply over two topics; a
// request written before the replay's reader is matched would be lost, hence
// SampleClient::WaitForServer.
#ifndef CAMRL_COMMON_TRANSPORT_SAMPLE_CHANNEL_H_
#define CAMRL_COMMON_TRANSPORT_SAMPLE_CHANNEL_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/status.h"
#include "common/messages/messages.h"
#include "common/transport/participant.h"

namespace camrl::transport {

struct SampleClientOptions {
  std::uint32_t learner_id = 0;  // replies for other learners are ignored
  std::uint32_t batch_size = 32;
  // Requests kept outstanding so the learner never idles on the network (>= 1; 2 means
  // one batch is on the wire while the learner trains on the previous one).
  int in_flight = 2;
  // A request unanswered for this long is sent again (the replay may have restarted). A
  // replay that is still holding the first copy answers it once: it skips the resend.
  std::chrono::milliseconds resend_after{10000};
  // Expected action_dim of replies (0 discrete, 3 continuous; -1 = accept any).
  int expected_action_dim = -1;
};

// Learner side. Owns a thread that takes replies. Next() may be called from one thread.
// Request ids start at a random value in [2^32, 2^62), so the ids of a restarted learner
// (same learner_id) never repeat those the replay has already answered.
class SampleClient {
 public:
  struct Counters {
    std::uint64_t requests_sent = 0;
    std::uint64_t requests_resent = 0;
    std::uint64_t replies_received = 0;
    std::uint64_t replies_rejected = 0;  // failed ValidateSampleBatch or unknown request id
    std::string last_rejection;          // why the latest rejected reply was refused
    std::uint64_t wait_ns = 0;           // time Next() spent waiting for a reply
  };

  static StatusOr<std::unique_ptr<SampleClient>> Create(const Participant& participant,
                                                        const SampleClientOptions& options);
  ~SampleClient();

  // Waits until a replay's request reader and reply writer are both matched.
  // DeadlineExceeded (naming the experiment) after `timeout`.
  Status WaitForServer(std::chrono::milliseconds timeout);

  // Tops the outstanding requests up to in_flight, then waits up to `timeout` for the
  // oldest-arrived reply and moves it into *batch (its vectors are reused). Returns
  // DeadlineExceeded on timeout (requests stay outstanding; call again), Cancelled when
  // *cancel becomes true.
  Status Next(SampleBatch* batch, std::chrono::milliseconds timeout,
              const std::atomic<bool>* cancel = nullptr);

  Counters counters() const;

  struct Impl;

 private:
  explicit SampleClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct SampleServerOptions {
  std::uint32_t max_batch = 4096;  // larger requests are rejected (ValidateSampleRequest)
  // (learner_id, request_id) pairs remembered as answered; a request already answered is a
  // resend (its reply is on the wire or was taken) and is skipped, not sampled again.
  std::size_t answered_memory = 4096;
};

// Replay side. Owns a thread that takes requests and, for each valid one, calls
// `handler(request, &reply)`; when the handler returns OK, the reply (learner_id and
// request_id already filled in) is written back. The handler may block (awaiting the rate
// limiter); requests queue meanwhile. A failing handler means no reply for that request
// (the client resends later). A request whose (learner_id, request_id) was already
// answered is skipped and counted as a duplicate, so a resend never costs a second batch.
class SampleServer {
 public:
  using Handler = std::function<Status(const SampleRequest& request, SampleBatch* reply)>;
  struct Counters {
    std::uint64_t requests = 0;
    std::uint64_t rejected = 0;     // invalid requests
    std::uint64_t replies = 0;
    std::uint64_t handler_failures = 0;
    std::uint64_t duplicates = 0;   // resends of requests already answered, skipped
  };

  static StatusOr<std::unique_ptr<SampleServer>> Create(const Participant& participant,
                                                        const SampleServerOptions& options,
                                                        Handler handler);
  // Stops and joins; release a blocked handler first.
  ~SampleServer();

  Counters counters() const;

  struct Impl;

 private:
  explicit SampleServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_SAMPLE_CHANNEL_H_
