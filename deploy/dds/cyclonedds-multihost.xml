<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS across hosts: one named interface, multicast still off, discovery by unicast to a
     fixed list of peers. Replace every placeholder before use:
       LOCAL_ADDRESS   the address of the interface DDS may use on this host (e.g. a veth/bridge
                       address of the project's network namespaces, or a dedicated private link)
       PEER_ADDRESS_n  the addresses of the other hosts (one <Peer> per host; add or remove lines)
     Never point LOCAL_ADDRESS at an interface that reaches networks you do not control. -->
<CycloneDDS xmlns="https://cdds.io/config">
 <Domain Id="any">
  <General>
   <Interfaces><NetworkInterface address="LOCAL_ADDRESS"/></Interfaces>
   <AllowMulticast>false</AllowMulticast>
  </General>
  <Discovery>
   <ParticipantIndex>auto</ParticipantIndex>
   <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
   <Peers>
    <Peer address="LOCAL_ADDRESS"/>
    <Peer address="PEER_ADDRESS_1"/>
    <Peer address="PEER_ADDRESS_2"/>
   </Peers>
  </Discovery>
  <!-- A reader that NACKed missing samples NACKs again after 100 ms, not Cyclone's 1 s: late joiners
       across vendors (Fast DDS) get a latched topic's history in ~20 ms instead of ~1 s. -->
  <Internal><AutoReschedNackDelay>100ms</AutoReschedNackDelay></Internal>
 </Domain>
</CycloneDDS>
