// INTERNAL: plain structs (messages.h) <-> idlc-generated wire types (camrl.h).
// ToWire does not copy: the wire struct's sequences point into the plain struct's vectors
// (with _release = false), valid while the plain struct lives and is unchanged; dds_write
// serialises from them. FromWire copies out of a (loaned) sample.
#ifndef CAMRL_COMMON_TRANSPORT_WIRE_CONVERT_H_
#define CAMRL_COMMON_TRANSPORT_WIRE_CONVERT_H_

#include "camrl.h"
#include "common/transport/flow_channel.h"
#include "common/messages/messages.h"

namespace camrl::transport {

void ToWire(const TrajectoryChunk& in, camrl_wire_TrajectoryChunk* out);
void FromWire(const camrl_wire_TrajectoryChunk& in, TrajectoryChunk* out);

void ToWire(const SampleRequest& in, camrl_wire_SampleRequest* out);
void FromWire(const camrl_wire_SampleRequest& in, SampleRequest* out);

void ToWire(const SampleBatch& in, camrl_wire_SampleReply* out);
void FromWire(const camrl_wire_SampleReply& in, SampleBatch* out);

void ToWire(const Weights& in, camrl_wire_Weights* out);
void FromWire(const camrl_wire_Weights& in, Weights* out);

// `names` holds the wire StatValue array ToWire points into (keep it alive with `in`).
void ToWire(const RoleStats& in, std::vector<camrl_wire_StatValue>* values, camrl_wire_RoleStats* out);
void FromWire(const camrl_wire_RoleStats& in, RoleStats* out);

void ToWire(const ControlMessage& in, camrl_wire_Control* out);
void FromWire(const camrl_wire_Control& in, ControlMessage* out);

void ToWire(const FlowState& in, camrl_wire_FlowState* out);
void FromWire(const camrl_wire_FlowState& in, FlowState* out);

}  // namespace camrl::transport

#endif  // CAMRL_COMMON_TRANSPORT_WIRE_CONVERT_H_
