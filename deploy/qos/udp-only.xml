<?xml version="1.0" encoding="UTF-8"?>
<!-- roundup "udp-only" profile: no shared memory, every sample goes over
     UDPv4, so that Wireshark / tshark's RTPS dissector sees all of it.
     Between processes of one host the unicast data travels over the
     loopback interface (capture on "lo"); multicast discovery (SPDP) leaves
     by the default interface (capture on "any" to see both):
       tshark -i any -f "udp portrange 7400-65535" -Y rtps
     Use: capturing, debugging the wire, or hosts where /dev/shm is not
     shared (containers). Costs some CPU per sample against "default". -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>roundup_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="roundup_udp_only" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>roundup_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
