<?xml version="1.0" encoding="UTF-8"?>
<!-- Opt-in, for every service: discovery through a Fast DDS
     discovery server instead of multicast (networks without multicast). Start the server first
     (package fastdds-tools; deploy/setup.sh installs it):
         fastdds discovery -i 0 -l 10.77.0.1 -p 11811
     The server's address below is an example: IMP_DISCOVERY_SERVER=host:port (or
     the discovery-server flag) replaces it without editing, and is all it takes without this file.
     The interface is the host's interface on the server's subnet (or IMP_DDS_INTERFACE).
     Under a server each domain's endpoints are in the DDS partition "imp.domain.<N>", so one
     server serves several domains without mixing them (docs/deployment.md). -->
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
