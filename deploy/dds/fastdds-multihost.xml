<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS across hosts: UDPv4 on one named interface, discovery by unicast to a fixed list of
     peers, no multicast locators. Replace every placeholder before use:
       LOCAL_ADDRESS   the address of the interface DDS may use on this host
       PEER_ADDRESS_n  the addresses of the other hosts (one <locator> per host)
     Never point LOCAL_ADDRESS at an interface that reaches networks you do not control.
     Sockets receive into 1 MiB, as Cyclone's do, so that a briefly descheduled reader loses nothing. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
 <profiles>
  <transport_descriptors>
   <transport_descriptor>
    <transport_id>udp_host</transport_id>
    <type>UDPv4</type>
    <receiveBufferSize>1048576</receiveBufferSize>
    <interfaceWhiteList><address>LOCAL_ADDRESS</address></interfaceWhiteList>
   </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="multihost" is_default_profile="true">
   <rtps>
    <userTransports><transport_id>udp_host</transport_id></userTransports>
    <useBuiltinTransports>false</useBuiltinTransports>
    <builtin>
     <metatrafficUnicastLocatorList>
      <locator><udpv4><address>LOCAL_ADDRESS</address></udpv4></locator>
     </metatrafficUnicastLocatorList>
     <initialPeersList>
      <locator><udpv4><address>LOCAL_ADDRESS</address></udpv4></locator>
      <locator><udpv4><address>PEER_ADDRESS_1</address></udpv4></locator>
      <locator><udpv4><address>PEER_ADDRESS_2</address></udpv4></locator>
     </initialPeersList>
    </builtin>
    <defaultUnicastLocatorList>
     <locator><udpv4><address>LOCAL_ADDRESS</address></udpv4></locator>
    </defaultUnicastLocatorList>
   </rtps>
  </participant>
 </profiles>
</dds>
