# Configuration (protobuf text format): owned by the distributed-system work.
