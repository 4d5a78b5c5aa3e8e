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
