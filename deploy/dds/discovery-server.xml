<?xml version="1.0" encoding="UTF-8"?>
<!-- Adit "discovery-server" profile (opt-in, large fleets / routed networks): every
     participant is a CLIENT of a Fast DDS Discovery Server started with
       fastdds discovery -i 0 -l 127.0.0.1 -p 11811
     (replace 127.0.0.1 by the server host's address; the prefix is server id 0's default). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="adit_participant">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
