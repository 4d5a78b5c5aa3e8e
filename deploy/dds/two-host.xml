<?xml version="1.0" encoding="UTF-8"?>
<!-- Two hosts on one DDS domain over unicast (docs/deploy.md, "Two hosts"): a boat computer and a
     shore computer, each naming the interface that joins them. Multicast stays off, so discovery
     goes only to the peers listed: both hosts, the one this file runs on included (its own
     processes find each other through it). Set on each host:
       HARBOUR_DDS_INTERFACE  the interface towards the other host (e.g. eth0, wlan0)
       HARBOUR_BOAT_ADDRESS   the boat computer's address on it (default 169.254.77.1)
       HARBOUR_SHORE_ADDRESS  the shore computer's address on it (default 169.254.77.2) -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="${HARBOUR_DDS_INTERFACE}"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <!-- A reliable writer keeps what a reader has not acknowledged. A reader whose process died
         (SIGKILL) stays matched until its participant's lease (10 s) runs out; with Cyclone's
         initial watermark (30 kB, about 60 states) the writer's history was full within 1.5 s of
         a real-time run and every other reader lost the stream with it. 8 MB holds more than
         the lease's worth of states for many vessels (docs/reliability.md). -->
    <Internal>
      <Watermarks><WhcHigh>8MB</WhcHigh><WhcHighInit>8MB</WhcHighInit></Watermarks>
    </Internal>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${HARBOUR_BOAT_ADDRESS:-169.254.77.1}"/>
        <Peer address="${HARBOUR_SHORE_ADDRESS:-169.254.77.2}"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
