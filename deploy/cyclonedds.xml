<?xml version="1.0" encoding="UTF-8"?>
<!-- camrl's Cyclone DDS 0.10 configuration (see /work/shared/DDS-NOTES.md for the measurements).
     The transport sets CYCLONEDDS_URI=file://<this file> when the user has not set it
     (common/transport/dds_config.h), and CAMRL_DDS_RCVBUF to min(4 MiB, net.core.rmem_max)
     because a socket-buffer minimum above rmem_max makes participant creation fail.
     Single host / loopback. Across hosts use cyclonedds-hosts.xml. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <!-- Large samples (12 KiB frames x K, 1.2 MB weights, 0.8 MB sample replies): big
           datagrams and big fragments. Together with the socket buffer and WhcHigh below this
           took 300 KiB throughput from ~1.3 to ~4-5 GB/s. -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Internal>
      <!-- Acknowledgements at once. Each write piggybacks a heartbeat, but by default it asks
           the readers to answer only when the previous write was at least 80 ms (4/5 of the
           100 ms interval) earlier, or the last answer-requesting heartbeat at least `min`
           (5 ms) earlier. A writer that waits for the ack of every chunk before the next
           (replay.flow_counts_staged) writes sooner, so its ack waited for the periodic
           heartbeat: 25 ms apart while a large sample is unacknowledged, the first skipped
           as too close to the piggybacked one, so 50 ms per chunk. With min 0 a write that
           leaves a large sample unacknowledged always asks, and the ack takes a round trip. -->
      <HeartbeatInterval min="0 ms">100 ms</HeartbeatInterval>
      <SocketReceiveBufferSize min="${CAMRL_DDS_RCVBUF:-default}"/>
      <Watermarks>
        <WhcHigh>4MB</WhcHigh>
      </Watermarks>
    </Internal>
    <Discovery>
      <!-- Loopback has no multicast: unicast discovery allows only 10 participants per host
           by default; replay + learner + many actors + tests need more. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
