# idl/: protobuf messages (checkpoints, configs) and DDS types (compiled by idlc).
