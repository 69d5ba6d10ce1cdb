<?xml version="1.0" encoding="UTF-8"?>
<!-- camrl's Cyclone DDS 0.10 configuration for processes on SEVERAL hosts or containers.
     Use: CYCLONEDDS_URI=file:///path/to/cyclonedds-hosts.xml CAMRL_DDS_IFACE=eth0 \
          CAMRL_DDS_PEERS_1=10.0.0.1 CAMRL_DDS_PEERS_2=10.0.0.2 camrl ...
     Multicast across Docker networks is unreliable, so discovery is unicast to listed peers.
     Give addresses, not host names: a peer whose name does not resolve at start-up is dropped
     and never retried. Same large-sample tuning as cyclonedds.xml. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${CAMRL_DDS_IFACE:-eth0}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Internal>
      <SocketReceiveBufferSize min="${CAMRL_DDS_RCVBUF:-default}"/>
      <Watermarks>
        <WhcHigh>4MB</WhcHigh>
      </Watermarks>
    </Internal>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${CAMRL_DDS_PEERS_1:-127.0.0.1}"/>
        <Peer address="${CAMRL_DDS_PEERS_2:-127.0.0.1}"/>
        <Peer address="${CAMRL_DDS_PEERS_3:-127.0.0.1}"/>
        <Peer address="${CAMRL_DDS_PEERS_4:-127.0.0.1}"/>
        <Peer address="${CAMRL_DDS_PEERS_5:-127.0.0.1}"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
