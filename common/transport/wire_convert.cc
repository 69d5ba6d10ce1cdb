#include "common/transport/wire_convert.h"

#include <cstring>

namespace camrl::transport {
namespace {

// Points a wire sequence at a vector's storage without copying.
template <typename Seq, typename T>
void View(const std::vector<T>& v, Seq* seq) {
  using Elem = std::remove_pointer_t<decltype(seq->_buffer)>;
  static_assert(sizeof(Elem) == sizeof(T), "element size mismatch");
  seq->_length = static_cast<std::uint32_t>(v.size());
  seq->_maximum = seq->_length;
  seq->_buffer = reinterpret_cast<Elem*>(const_cast<T*>(v.data()));
  seq->_release = false;
}

// assign, not resize + memcpy: resize would zero-fill the new storage first, which for
// frame sequences doubled the memory traffic of every received chunk.
template <typename Seq, typename T>
void Copy(const Seq& seq, std::vector<T>* v) {
  static_assert(sizeof(*seq._buffer) == sizeof(T), "element size mismatch");
  const T* begin = reinterpret_cast<const T*>(seq._buffer);
  v->assign(begin, begin + seq._length);
}

}  // namespace

void ToWire(const TrajectoryChunk& in, camrl_wire_TrajectoryChunk* out) {
  out->actor_id = in.actor_id;
  out->env_index = in.env_index;
  out->episode_id = in.episode_id;
  out->seq = in.sequence;
  out->policy_version = in.policy_version;
  out->first_step = in.first_step;
  out->episode_end = in.episode_end;
  out->action_dim = in.action_dim;
  View(in.frames, &out->frames);
  View(in.actions, &out->actions);
  View(in.continuous_actions, &out->continuous_actions);
  View(in.rewards, &out->rewards);
  View(in.errors, &out->errors);
  View(in.terminals, &out->terminals);
}

void FromWire(const camrl_wire_TrajectoryChunk& in, TrajectoryChunk* out) {
  out->actor_id = in.actor_id;
  out->env_index = in.env_index;
  out->episode_id = in.episode_id;
  out->sequence = in.seq;
  out->policy_version = in.policy_version;
  out->first_step = in.first_step;
  out->episode_end = in.episode_end;
  out->action_dim = in.action_dim;
  Copy(in.frames, &out->frames);
  Copy(in.actions, &out->actions);
  Copy(in.continuous_actions, &out->continuous_actions);
  Copy(in.rewards, &out->rewards);
  Copy(in.errors, &out->errors);
  Copy(in.terminals, &out->terminals);
}

void ToWire(const SampleRequest& in, camrl_wire_SampleRequest* out) {
  out->learner_id = in.learner_id;
  out->request_id = in.request_id;
  out->batch_size = in.batch_size;
}

void FromWire(const camrl_wire_SampleRequest& in, SampleRequest* out) {
  out->learner_id = in.learner_id;
  out->request_id = in.request_id;
  out->batch_size = in.batch_size;
}

void ToWire(const SampleBatch& in, camrl_wire_SampleReply* out) {
  out->learner_id = in.learner_id;
  out->request_id = in.request_id;
  out->batch_size = in.batch_size;
  out->action_dim = in.action_dim;
  out->replay_size = in.replay_size;
  out->inserted_total = in.inserted_total;
  View(in.obs, &out->obs);
  View(in.next_obs, &out->next_obs);
  View(in.actions, &out->actions);
  View(in.continuous_actions, &out->continuous_actions);
  View(in.rewards, &out->rewards);
  View(in.terminals, &out->terminals);
}

void FromWire(const camrl_wire_SampleReply& in, SampleBatch* out) {
  out->learner_id = in.learner_id;
  out->request_id = in.request_id;
  out->batch_size = in.batch_size;
  out->action_dim = in.action_dim;
  out->replay_size = in.replay_size;
  out->inserted_total = in.inserted_total;
  Copy(in.obs, &out->obs);
  Copy(in.next_obs, &out->next_obs);
  Copy(in.actions, &out->actions);
  Copy(in.continuous_actions, &out->continuous_actions);
  Copy(in.rewards, &out->rewards);
  Copy(in.terminals, &out->terminals);
}

void ToWire(const Weights& in, camrl_wire_Weights* out) {
  out->version = in.version;
  out->learner_step = in.learner_step;
  out->architecture_hash = in.architecture_hash;
  out->checksum = in.checksum;
  View(in.payload, &out->payload);
}

void FromWire(const camrl_wire_Weights& in, Weights* out) {
  out->version = in.version;
  out->learner_step = in.learner_step;
  out->architecture_hash = in.architecture_hash;
  out->checksum = in.checksum;
  Copy(in.payload, &out->payload);
}

void ToWire(const RoleStats& in, std::vector<camrl_wire_StatValue>* values, camrl_wire_RoleStats* out) {
  out->role = const_cast<char*>(in.role.c_str());
  out->id = in.id;
  out->time_ns = in.time_ns;
  values->resize(in.values.size());
  for (std::size_t i = 0; i < in.values.size(); ++i) {
    (*values)[i].name = const_cast<char*>(in.values[i].first.c_str());
    (*values)[i].value = in.values[i].second;
  }
  out->values._length = static_cast<std::uint32_t>(values->size());
  out->values._maximum = out->values._length;
  out->values._buffer = values->data();
  out->values._release = false;
}

void FromWire(const camrl_wire_RoleStats& in, RoleStats* out) {
  out->role = in.role ? in.role : "";
  out->id = in.id;
  out->time_ns = in.time_ns;
  out->values.clear();
  out->values.reserve(in.values._length);
  for (std::uint32_t i = 0; i < in.values._length; ++i) {
    const auto& v = in.values._buffer[i];
    out->values.emplace_back(v.name ? v.name : "", v.value);
  }
}

void ToWire(const ControlMessage& in, camrl_wire_Control* out) {
  out->command = static_cast<std::uint32_t>(in.command);
  out->issued_ns = in.issued_ns;
  out->reason = const_cast<char*>(in.reason.c_str());
}

void FromWire(const camrl_wire_Control& in, ControlMessage* out) {
  out->command = static_cast<ControlCommand>(in.command);
  out->issued_ns = in.issued_ns;
  out->reason = in.reason ? in.reason : "";
}

void ToWire(const FlowState& in, camrl_wire_FlowState* out) {
  out->seq = in.sequence;
  out->accepting = in.accepting;
  out->inserted_total = in.inserted_total;
  out->staged_chunks = in.staged_chunks;
  out->staging_capacity = in.staging_capacity;
  out->issued_ns = in.issued_ns;
}

void FromWire(const camrl_wire_FlowState& in, FlowState* out) {
  out->sequence = in.seq;
  out->accepting = in.accepting;
  out->inserted_total = in.inserted_total;
  out->staged_chunks = in.staged_chunks;
  out->staging_capacity = in.staging_capacity;
  out->issued_ns = in.issued_ns;
}

}  // namespace camrl::transport
