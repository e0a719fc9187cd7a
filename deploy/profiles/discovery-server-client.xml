<?xml version="1.0" encoding="UTF-8"?>
<!-- Opt-in: discovery through a Fast DDS discovery server instead of multicast (networks
     without multicast). Start the server first, on the host whose address is below:
         fastdds discovery -i 0 -l 10.77.0.1 -p 11811
     (package fastdds-tools; deploy/setup.sh installs it). Every service then uses
         --dds-profile deploy/profiles/discovery-server-client.xml
     Clients only learn about endpoints they match; `imp ps`, `imp tail` and imp-logger need
     to see everything: give them discovery-server-superclient.xml. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="imp">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.77.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
