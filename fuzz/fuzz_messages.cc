// Fuzz target: every DDS message type as a reader receives it. The input builds the
// idlc-generated wire struct (what Cyclone hands the reader after deserialising), with
// arbitrary scalars, NaN/Inf floats, declared counts (batch_size, action_dim, num_steps)
// that disagree with the sequence lengths, huge declared sizes, wrong versions, hashes and
// checksums, null strings; FromWire converts it and the validator of its type judges it.
#include <fuzzer/FuzzedDataProvider.h>
#include <google/protobuf/stubs/logging.h>

#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "camrl.h"
#include "common/nn/checkpoint/checkpoint.h"
#include "common/transport/flow_channel.h"
#include "common/messages/validate.h"
#include "common/transport/wire_convert.h"
#include "fuzz/fuzz_targets.h"

namespace camrl::fuzz {
namespace {

using namespace camrl::transport;

enum Type { kChunk, kRequest, kReply, kWeights, kStats, kControl, kFlow, kTypes };

// A length near `expected` most of the time (so the validators' later checks are reached),
// else anything up to a little more.
std::size_t Length(FuzzedDataProvider* in, std::size_t expected) {
  switch (in->ConsumeIntegralInRange<int>(0, 5)) {
    case 0: case 1: return expected;
    case 2: return expected + 1;
    case 3: return expected > 0 ? expected - 1 : 0;
    case 4: return 0;
    default: return in->ConsumeIntegralInRange<std::size_t>(0, expected + 64);
  }
}

// Step/batch counts: mostly 0..4 (each step carries a 12 KB frame, and small inputs keep
// the fuzzer fast), sometimes up to `max`.
std::size_t Steps(FuzzedDataProvider* in, std::size_t max) {
  return in->ConsumeIntegralInRange<int>(0, 7) == 0 ? in->ConsumeIntegralInRange<std::size_t>(0, max)
                                                    : in->ConsumeIntegralInRange<std::size_t>(0, 4);
}

float AnyFloat(FuzzedDataProvider* in) {
  switch (in->ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return std::numeric_limits<float>::quiet_NaN();
    case 1: return std::numeric_limits<float>::infinity();
    case 2: return -std::numeric_limits<float>::infinity();
    case 3: {
      const std::uint32_t bits = in->ConsumeIntegral<std::uint32_t>();
      float f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    }
    default: return in->ConsumeFloatingPointInRange<float>(-2.f, 2.f);
  }
}

double AnyDouble(FuzzedDataProvider* in) {
  const std::uint64_t bits = in->ConsumeIntegral<std::uint64_t>();
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return in->ConsumeBool() ? d : static_cast<double>(in->ConsumeIntegral<std::int32_t>());
}

// 32-bit counts: usually small, sometimes the extremes.
std::uint32_t Count(FuzzedDataProvider* in, std::uint32_t typical_max) {
  switch (in->ConsumeIntegralInRange<int>(0, 5)) {
    case 0: return 0;
    case 1: return std::numeric_limits<std::uint32_t>::max();
    case 2: return in->ConsumeIntegral<std::uint32_t>();
    default: return in->ConsumeIntegralInRange<std::uint32_t>(1, typical_max);
  }
}

// Storage of one wire sequence: `v` owns the elements, the wire struct points into it with
// _maximum set to anything (a reader must use _length only).
template <typename T, typename Seq>
void Point(FuzzedDataProvider* in, std::vector<T>* v, Seq* seq) {
  seq->_length = static_cast<std::uint32_t>(v->size());
  seq->_maximum = in->ConsumeBool() ? seq->_length : in->ConsumeIntegral<std::uint32_t>();
  seq->_buffer = reinterpret_cast<decltype(seq->_buffer)>(v->data());
  seq->_release = false;
}

// The vectors a wire struct's sequences point into, alive as long as this is. Add keeps a
// vector at once; PointAll then points each sequence at its vector in the order added (so
// the input is read as it always was: every vector first, then each sequence's _maximum).
class WireStorage {
 public:
  template <typename T, typename Seq>
  void Add(std::vector<T> v, Seq* seq) {
    auto kept = std::make_shared<std::vector<T>>(std::move(v));
    point_.push_back([kept, seq](FuzzedDataProvider* in) { Point(in, kept.get(), seq); });
  }
  void PointAll(FuzzedDataProvider* in) {
    for (const auto& point : point_) point(in);
  }

 private:
  std::vector<std::function<void(FuzzedDataProvider*)>> point_;  // each holds its vector
};

std::vector<std::uint8_t> Bytes(FuzzedDataProvider* in, std::size_t n) {
  std::vector<std::uint8_t> v(n);
  const std::size_t head = std::min<std::size_t>(n, in->ConsumeIntegralInRange<std::size_t>(0, 64));
  for (std::size_t i = 0; i < head; ++i) v[i] = in->ConsumeIntegral<std::uint8_t>();
  return v;
}

std::vector<float> Floats(FuzzedDataProvider* in, std::size_t n) {
  std::vector<float> v(n);
  for (float& f : v) f = in->ConsumeBool() ? AnyFloat(in) : in->ConsumeFloatingPointInRange<float>(-1.f, 1.f);
  return v;
}

template <typename T, typename Seq>
bool Same(const std::vector<T>& v, const Seq& seq) {
  return v.size() == seq._length &&
         (v.empty() || std::memcmp(v.data(), seq._buffer, v.size() * sizeof(T)) == 0);
}

// The string a reader may find in a wire string field: null, empty or any text.
const char* WireString(FuzzedDataProvider* in, std::string* storage) {
  if (in->ConsumeIntegralInRange<int>(0, 7) == 0) return nullptr;
  *storage = in->ConsumeRandomLengthString(32);
  return storage->c_str();
}

Status Chunk(FuzzedDataProvider* in) {
  ChunkLimits limits;
  const int kind = in->ConsumeIntegralInRange<int>(0, 2);
  limits.num_actions = kind == 0 ? 5 : kind == 1 ? 7 : 0;
  limits.max_steps = in->ConsumeBool() ? 64 : in->ConsumeIntegralInRange<int>(1, 1000);
  const std::size_t n = Steps(in, 70);
  const bool continuous = in->ConsumeBool();
  const std::uint32_t dim = in->ConsumeBool() ? (continuous ? 3 : 0) : Count(in, 8);

  camrl_wire_TrajectoryChunk w{};
  w.actor_id = in->ConsumeIntegral<std::uint32_t>();
  w.env_index = in->ConsumeIntegral<std::uint32_t>();
  w.episode_id = in->ConsumeIntegral<std::uint64_t>();
  w.seq = in->ConsumeIntegral<std::uint64_t>();
  w.policy_version = in->ConsumeIntegral<std::uint64_t>();
  w.first_step = Count(in, 1000);
  w.episode_end = in->ConsumeBool();
  w.action_dim = dim;
  WireStorage storage;
  storage.Add(Bytes(in, Length(in, (n + 1) * kFrameBytes)), &w.frames);
  std::vector<std::int32_t> actions(Length(in, continuous ? 0 : n));
  for (auto& a : actions) a = in->ConsumeBool() ? in->ConsumeIntegralInRange<int>(0, 6) : in->ConsumeIntegral<int>();
  storage.Add(std::move(actions), &w.actions);
  storage.Add(Floats(in, Length(in, continuous ? n * 3 : 0)), &w.continuous_actions);
  storage.Add(Floats(in, Length(in, n)), &w.rewards);
  storage.Add(Floats(in, Length(in, n)), &w.errors);
  storage.Add(Bytes(in, Length(in, n)), &w.terminals);
  storage.PointAll(in);

  TrajectoryChunk c;
  FromWire(w, &c);
  CAMRL_CHECK(c.actor_id == w.actor_id && c.sequence == w.seq && c.action_dim == w.action_dim);
  CAMRL_CHECK(Same(c.frames, w.frames) && Same(c.actions, w.actions) &&
              Same(c.continuous_actions, w.continuous_actions) && Same(c.rewards, w.rewards) &&
              Same(c.errors, w.errors) && Same(c.terminals, w.terminals));
  ChunkRejectReason reason = ChunkRejectReason::kCount;
  Status s = ValidateChunk(c, limits, &reason);
  CAMRL_CHECK(s.ok() == (reason == ChunkRejectReason::kNone));
  CAMRL_CHECK(std::string(ChunkRejectReasonName(reason)) != "unknown");
  if (!s.ok()) return s;
  // Accepted: exactly the shape the replay relies on.
  const std::size_t steps = static_cast<std::size_t>(c.num_steps());
  CAMRL_CHECK(steps >= 1 && steps <= static_cast<std::size_t>(limits.max_steps));
  CAMRL_CHECK(c.frames.size() == (steps + 1) * kFrameBytes && c.errors.size() == steps &&
              c.terminals.size() == steps);
  if (limits.num_actions > 0) {
    CAMRL_CHECK(c.actions.size() == steps);
    for (int a : c.actions) CAMRL_CHECK(a >= 0 && a < limits.num_actions);
  } else {
    CAMRL_CHECK(c.continuous_actions.size() == steps * 3);
  }
  camrl_wire_TrajectoryChunk back{};
  ToWire(c, &back);
  CAMRL_CHECK(Same(c.frames, back.frames) && Same(c.rewards, back.rewards) && back.seq == w.seq);
  return s;
}

Status Request(FuzzedDataProvider* in) {
  camrl_wire_SampleRequest w{};
  w.learner_id = in->ConsumeIntegral<std::uint32_t>();
  w.request_id = in->ConsumeIntegral<std::uint64_t>();
  w.batch_size = Count(in, 4096);
  SampleRequest r;
  FromWire(w, &r);
  CAMRL_CHECK(r.learner_id == w.learner_id && r.request_id == w.request_id && r.batch_size == w.batch_size);
  const std::uint32_t max_batch = in->ConsumeIntegralInRange<std::uint32_t>(1, 4096);
  Status s = ValidateSampleRequest(r, max_batch);
  if (s.ok()) CAMRL_CHECK(r.batch_size >= 1 && r.batch_size <= max_batch);
  return s;
}

Status Reply(FuzzedDataProvider* in) {
  const std::size_t n = Steps(in, 40);
  const bool continuous = in->ConsumeBool();
  camrl_wire_SampleReply w{};
  w.learner_id = in->ConsumeIntegral<std::uint32_t>();
  w.request_id = in->ConsumeIntegral<std::uint64_t>();
  w.batch_size = in->ConsumeBool() ? static_cast<std::uint32_t>(n) : Count(in, 64);
  w.action_dim = in->ConsumeBool() ? (continuous ? 3 : 0) : Count(in, 8);
  w.replay_size = in->ConsumeIntegral<std::uint64_t>();
  w.inserted_total = in->ConsumeIntegral<std::uint64_t>();
  WireStorage storage;
  storage.Add(Bytes(in, Length(in, n * kFrameBytes)), &w.obs);
  storage.Add(Bytes(in, Length(in, n * kFrameBytes)), &w.next_obs);
  std::vector<std::int32_t> actions(Length(in, continuous ? 0 : n));
  for (auto& a : actions) a = in->ConsumeIntegral<int>();
  storage.Add(std::move(actions), &w.actions);
  storage.Add(Floats(in, Length(in, continuous ? n * 3 : 0)), &w.continuous_actions);
  storage.Add(Floats(in, Length(in, n)), &w.rewards);
  storage.Add(Bytes(in, Length(in, n)), &w.terminals);
  storage.PointAll(in);

  SampleBatch b;
  FromWire(w, &b);
  CAMRL_CHECK(b.batch_size == w.batch_size && b.action_dim == w.action_dim && b.request_id == w.request_id);
  CAMRL_CHECK(Same(b.obs, w.obs) && Same(b.next_obs, w.next_obs) && Same(b.actions, w.actions) &&
              Same(b.continuous_actions, w.continuous_actions) && Same(b.rewards, w.rewards) &&
              Same(b.terminals, w.terminals));
  const int expected_dim = in->ConsumeIntegralInRange<int>(-1, 3);
  Status s = ValidateSampleBatch(b, expected_dim);
  if (!s.ok()) return s;
  // Accepted: the learner indexes every vector by batch_size and action_dim.
  const std::size_t m = b.batch_size;
  CAMRL_CHECK(m >= 1 && b.obs.size() == m * kFrameBytes && b.next_obs.size() == m * kFrameBytes);
  CAMRL_CHECK(b.rewards.size() == m && b.terminals.size() == m);
  CAMRL_CHECK(b.continuous_actions.size() == m * b.action_dim);
  if (b.action_dim == 0) CAMRL_CHECK(b.actions.size() == m);
  if (expected_dim >= 0) CAMRL_CHECK(b.action_dim == static_cast<std::uint32_t>(expected_dim));
  camrl_wire_SampleReply back{};
  ToWire(b, &back);
  CAMRL_CHECK(Same(b.obs, back.obs) && Same(b.rewards, back.rewards) && back.batch_size == w.batch_size);
  return s;
}

Status WeightsMessage(FuzzedDataProvider* in) {
  camrl_wire_Weights w{};
  w.version = in->ConsumeIntegral<std::uint64_t>();
  w.learner_step = in->ConsumeIntegral<std::uint64_t>();
  w.architecture_hash = in->ConsumeIntegral<std::uint64_t>();
  const int checksum_kind = in->ConsumeIntegralInRange<int>(0, 2);
  const std::uint64_t raw_checksum = in->ConsumeIntegral<std::uint64_t>();
  const int hash_kind = in->ConsumeIntegralInRange<int>(0, 2);
  const std::uint64_t other_hash = in->ConsumeIntegral<std::uint64_t>();
  const std::size_t max_payload = in->ConsumeBool() ? std::size_t{256} << 20
                                                    : in->ConsumeIntegralInRange<std::size_t>(0, 4096);
  std::string body = in->ConsumeRemainingBytesAsString();
  std::vector<std::uint8_t> payload(body.begin(), body.end());
  w.checksum = checksum_kind == 0 ? raw_checksum : PayloadChecksum(payload.data(), payload.size());
  Point(in, &payload, &w.payload);
  Weights m;
  FromWire(w, &m);
  CAMRL_CHECK(m.version == w.version && m.checksum == w.checksum && Same(m.payload, w.payload));
  const std::uint64_t expected = hash_kind == 0 ? 0 : hash_kind == 1 ? w.architecture_hash : other_hash;
  Status s = ValidateWeights(m, expected, max_payload);
  if (!s.ok()) return s;
  CAMRL_CHECK(!m.payload.empty() && m.payload.size() <= max_payload);
  CAMRL_CHECK(m.checksum == PayloadChecksum(m.payload.data(), m.payload.size()));
  // What an actor does next with accepted weights (the full load is fuzz_checkpoint's).
  StatusOr<checkpoint::WeightsInfo> info = checkpoint::PeekWeights(
      std::string_view(reinterpret_cast<const char*>(m.payload.data()), m.payload.size()));
  return info.ok() ? s : info.status();
}

Status Stats(FuzzedDataProvider* in) {
  std::string role_storage;
  camrl_wire_RoleStats w{};
  w.role = const_cast<char*>(WireString(in, &role_storage));
  w.id = in->ConsumeIntegral<std::uint32_t>();
  w.time_ns = in->ConsumeIntegral<std::uint64_t>();
  const std::size_t count = in->ConsumeIntegralInRange<std::size_t>(0, 40);
  std::vector<std::string> names(count);
  std::vector<camrl_wire_StatValue> values(count);
  for (std::size_t i = 0; i < count; ++i) {
    values[i].name = const_cast<char*>(WireString(in, &names[i]));
    values[i].value = AnyDouble(in);
  }
  Point(in, &values, &w.values);
  RoleStats s;
  FromWire(w, &s);
  CAMRL_CHECK(s.role == (w.role ? w.role : "") && s.values.size() == count);
  for (std::size_t i = 0; i < count; ++i) {
    CAMRL_CHECK(s.values[i].first == (values[i].name ? values[i].name : ""));
  }
  Status st = ValidateRoleStats(s);
  if (!st.ok()) return st;
  CAMRL_CHECK(!s.role.empty());
  std::vector<camrl_wire_StatValue> back_values;
  camrl_wire_RoleStats back{};
  ToWire(s, &back_values, &back);
  CAMRL_CHECK(back.values._length == count && std::string(back.role) == s.role);
  return st;
}

// Control and flow: exact conversion, then the validators the readers apply (an accepted
// control message is a stop with a bounded reason; an accepted flow state is consistent).
Status Control(FuzzedDataProvider* in) {
  std::string reason;
  camrl_wire_Control w{};
  w.command = in->ConsumeBool() ? 1 : in->ConsumeIntegral<std::uint32_t>();
  w.issued_ns = in->ConsumeIntegral<std::uint64_t>();
  w.reason = const_cast<char*>(WireString(in, &reason));
  ControlMessage m;
  FromWire(w, &m);
  CAMRL_CHECK(static_cast<std::uint32_t>(m.command) == w.command && m.issued_ns == w.issued_ns &&
              m.reason == (w.reason ? w.reason : ""));
  camrl_wire_Control back{};
  ToWire(m, &back);
  CAMRL_CHECK(back.command == w.command && std::string(back.reason) == m.reason);
  const Status st = ValidateControl(m);
  if (st.ok()) CAMRL_CHECK(m.command == ControlCommand::kStop && m.reason.size() <= kMaxControlReasonBytes);
  return st;
}

Status Flow(FuzzedDataProvider* in) {
  camrl_wire_FlowState w{};
  w.seq = in->ConsumeIntegral<std::uint64_t>();
  w.accepting = in->ConsumeBool();
  w.inserted_total = in->ConsumeIntegral<std::uint64_t>();
  w.staged_chunks = in->ConsumeIntegral<std::uint32_t>();
  w.staging_capacity = in->ConsumeIntegral<std::uint32_t>();
  w.issued_ns = in->ConsumeIntegral<std::uint64_t>();
  FlowState f;
  FromWire(w, &f);
  camrl_wire_FlowState back{};
  ToWire(f, &back);
  CAMRL_CHECK(back.seq == w.seq && back.accepting == w.accepting && back.inserted_total == w.inserted_total &&
              back.staged_chunks == w.staged_chunks && back.staging_capacity == w.staging_capacity &&
              back.issued_ns == w.issued_ns);
  const Status st = ValidateFlowState(f);
  if (st.ok()) CAMRL_CHECK(f.staging_capacity > 0 && (!f.accepting || f.staged_chunks < f.staging_capacity));
  return st;
}

}  // namespace

Status FuzzMessages(const std::uint8_t* data, std::size_t size) {
  // protobuf (PeekWeights) logs every invalid UTF-8 string it parses; statuses say enough.
  static const bool silenced = [] {
    google::protobuf::SetLogHandler([](google::protobuf::LogLevel, const char*, int, const std::string&) {});
    return true;
  }();
  (void)silenced;
  if (size == 0) return InvalidArgumentError("empty input");
  FuzzedDataProvider in(data + 1, size - 1);
  switch (data[0] % kTypes) {
    case kChunk: return Chunk(&in);
    case kRequest: return Request(&in);
    case kReply: return Reply(&in);
    case kWeights: return WeightsMessage(&in);
    case kStats: return Stats(&in);
    case kControl: return Control(&in);
    default: return Flow(&in);
  }
}

}  // namespace camrl::fuzz

CAMRL_FUZZ_MAIN(FuzzMessages)
