<?xml version="1.0" encoding="UTF-8"?>
<!-- Opt-in: standard DDS discovery by multicast on ONE chosen interface, so that learners
     and simulators on several machines of a LAN find each other. Edit the address below to
     this machine's address on that LAN (never use it on a network you may not multicast on;
     shared memory is off so that every exchange crosses the chosen interface).
     Use: every service with --dds-profile deploy/profiles/lan-multicast.xml -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_lan</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>10.77.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="imp">
      <rtps>
        <userTransports><transport_id>udp_lan</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
