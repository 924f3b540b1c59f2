<?xml version="1.0" encoding="UTF-8" ?>
<!--
  teleop_record's default participant: config/fastdds/loopback.xml (UDPv4 on 127.0.0.1 only,
  unicast discovery through initial peers on 127.0.0.1, no shared memory, no multicast, the
  built-in transports off) with two differences, both for a recorder that must be matched before
  the nodes start publishing:

  * leaseAnnouncement 100 ms instead of Fast DDS's 3 s. A participant started after the recorder
    (a node) sometimes learns of it only from its next periodic announcement: with 3 s, a node
    started after the recorder was, in about a third of the runs measured here, matched only
    0.5-3 s after it had started publishing (the recorder then misses those samples); with
    100 ms, in none. The cost is one small SPDP datagram per initial peer port every 100 ms.
  * 4 MiB socket buffers (capped by net.core.rmem_max / wmem_max): the recorder receives every
    topic of both nodes on one port; lock-step runs burst far above 1 kHz.

  Used when teleop_record gets no dds-profile option. With another profile (e.g. a copy of lan.xml
  for two hosts), add the same leaseAnnouncement to its participant's discovery_config.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>teleop_record_udp_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>16</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="teleop_record_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>teleop_record_udp_loopback</transport_id>
        </userTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <builtin>
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>100000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
