<!-- tunesim's host-local Cyclone DDS domain: the configuration tunesim-server and its clients
     use when CYCLONEDDS_URI is not set (sim_server/transport/dds_config.cpp; a test keeps the two
     equal). Loopback interface only, no multicast, unicast discovery to 127.0.0.1 over every
     participant index up to 120; a deleted writer waits at most 100 ms for acknowledgements.
     For third-party DDS tools on the same host (they see tunesim's typed topics, e.g.
     TUNESIM/sim/STATE of type tunesim::state_t):
       CYCLONEDDS_URI=file://$PWD/data/dds/cyclonedds-loopback.xml cyclonedds subscribe TUNESIM/sim/STATE -->
<CycloneDDS>
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
    <Internal>
      <WriterLingerDuration>100 ms</WriterLingerDuration>
    </Internal>
  </Domain>
</CycloneDDS>
