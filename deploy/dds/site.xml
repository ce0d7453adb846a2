<?xml version="1.0" encoding="UTF-8"?>
<!-- Adit "site" profile (opt-in): multi-host UDPv4 with multicast discovery on ONE named
     interface. Replace 192.168.10.5 with this host's address on the site network. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>adit_udp_site</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>192.168.10.5</address></interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="adit_participant">
      <rtps>
        <userTransports><transport_id>adit_udp_site</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
