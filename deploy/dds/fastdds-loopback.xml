<?xml version="1.0" encoding="UTF-8"?>
<!-- fgnmpc's default Fast DDS profile: UDPv4 on 127.0.0.1 only (no shared memory, no multicast
     locators), initial peer 127.0.0.1 with room for 32 participants on one domain, and explicit
     loopback unicast locators for discovery (metatraffic) and user traffic: without them Fast DDS
     adds its default multicast locator 239.255.0.1 and joins it on lo. Sockets receive into 1 MiB, as
     Cyclone's do (Fast DDS's default leaves the system's 208 KiB): a reader descheduled for a moment
     finds a fast loop's samples there instead of losing them. Identical to the built-in
     default of the Fast DDS backend (common/dds/fastdds/participant_qos.cc).
     Use: ParticipantConfig.config_file / -dds-config, or FASTRTPS_DEFAULT_PROFILES_FILE=deploy/dds/fastdds-loopback.xml
     for Fast DDS's own tools. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
 <profiles>
  <transport_descriptors>
   <transport_descriptor>
    <transport_id>udp_lo</transport_id>
    <type>UDPv4</type>
    <receiveBufferSize>1048576</receiveBufferSize>
    <maxInitialPeersRange>32</maxInitialPeersRange>
    <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
   </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="lo" is_default_profile="true">
   <rtps>
    <userTransports><transport_id>udp_lo</transport_id></userTransports>
    <useBuiltinTransports>false</useBuiltinTransports>
    <builtin>
     <metatrafficUnicastLocatorList>
      <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
     </metatrafficUnicastLocatorList>
     <initialPeersList>
      <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
     </initialPeersList>
    </builtin>
    <defaultUnicastLocatorList>
     <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
    </defaultUnicastLocatorList>
   </rtps>
  </participant>
 </profiles>
</dds>
