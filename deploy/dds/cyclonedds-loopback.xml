<?xml version="1.0" encoding="UTF-8"?>
<!-- fgnmpc's default Cyclone DDS configuration: loopback only, no multicast, unicast discovery of
     peers on 127.0.0.1. Identical to the built-in default (common/dds/cyclonedds/cyclone_domain.cc).
     Use: ParticipantConfig.config_file / -dds-config, or CYCLONEDDS_URI=file://$PWD/deploy/dds/cyclonedds-loopback.xml
     for Cyclone's own tools (ddsperf). AutoReschedNackDelay 100 ms (Cyclone's default: 1 s): a late
     joiner across vendors gets a latched topic's history in ~20 ms, not ~1 s. -->
<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">
 <General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
  <AllowMulticast>false</AllowMulticast></General>
 <Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
  <Peers><Peer address="127.0.0.1"/></Peers></Discovery>
 <Internal><AutoReschedNackDelay>100ms</AutoReschedNackDelay></Internal></Domain></CycloneDDS>
