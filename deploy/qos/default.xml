<?xml version="1.0" encoding="UTF-8"?>
<!-- roundup "default" profile: what every process uses without a profile,
     written out: shared memory for the data between processes of one host,
     UDPv4 for discovery and for peers on other hosts, multicast discovery
     (SIMPLE) on the process's domain. Use: one host, best throughput.
     Lease, announcements and names are set by the processes themselves
     (common/dds/src/node.cpp) and override what a profile says. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>roundup_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>roundup_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="roundup_default" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>roundup_shm</transport_id>
          <transport_id>roundup_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
