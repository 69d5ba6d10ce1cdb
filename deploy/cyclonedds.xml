<?xml version="1.0" encoding="UTF-8"?>
<!-- camrl's Cyclone DDS 0.10 configuration (docs/DEPLOY.md gives the measurements behind it).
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
      <!-- Not set here: HeartbeatInterval min="0 ms". A writer that waits for the ack of every
           chunk (replay.flow_counts_staged) waits 50 ms for it by default, because the
           heartbeat piggybacked on a write that follows the previous one within 80 ms does
           not ask for an answer and the second 25 ms periodic one does. min 0 makes every
           such write ask (ack p50 0.15 ms), but then the replay's staging queue under
           flow_counts_staged reached 5-18 chunks in a multi-process test where it stays at 3
           with this file, so the option would lose what it is for (docs/DEPLOY.md). -->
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
