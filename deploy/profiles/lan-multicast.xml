<?xml version="1.0" encoding="UTF-8"?>
<!-- Opt-in: standard DDS discovery by multicast on ONE chosen interface, so that learners
     and simulators on several machines of a LAN find each other. The interface is not in this
     file, so it works on every host unedited: name it per host with the environment variable
     IMP_DDS_INTERFACE or the dds-interface flag, as an interface name (eth1), an address
     of the host, or the LAN's subnet (192.168.10.0/24: the same value on every host).
     Without one the services refuse to start (exit 2): a UDP transport without an interface
     would send on every interface. Shared memory is off so that every exchange crosses the
     chosen interface. The same effect without this file: IMP_DDS_INTERFACE alone.
     Use: IMP_DDS_INTERFACE=192.168.10.0/24 imp-physics with the dds-profile flag naming this file -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_lan</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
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
