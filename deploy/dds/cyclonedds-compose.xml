<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS in the containers of deploy/docker-compose.yml: the container's own network
     interface (the private bridge network; the one interface besides loopback), multicast off,
     discovery by unicast to the other containers by service name (Docker's DNS). A peer whose
     container is not up yet does not resolve; it finds this one when it starts. -->
<CycloneDDS xmlns="https://cdds.io/config">
 <Domain Id="any">
  <General>
   <Interfaces><NetworkInterface autodetermine="true"/></Interfaces>
   <AllowMulticast>false</AllowMulticast>
  </General>
  <Discovery>
   <ParticipantIndex>auto</ParticipantIndex>
   <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
   <Peers>
    <Peer address="plant"/>
    <Peer address="perception"/>
    <Peer address="governor"/>
    <Peer address="nmpc"/>
    <Peer address="recorder"/>
    <Peer address="mission"/>
   </Peers>
  </Discovery>
  <!-- A reader that NACKed missing samples NACKs again after 100 ms, not Cyclone's 1 s: late joiners
       across vendors (Fast DDS) get a latched topic's history in ~20 ms instead of ~1 s. -->
  <Internal><AutoReschedNackDelay>100ms</AutoReschedNackDelay></Internal>
 </Domain>
</CycloneDDS>
