<?xml version="1.0" encoding="UTF-8"?>
<!-- roundup "discovery-server" profile: every process is a CLIENT of one
     Fast DDS discovery server instead of multicast discovery. Start the
     server first (server id 0, the GUID prefix below):
       fast-discovery-server -i 0 -l 127.0.0.1 -p 11811
     (or `fastdds discovery -i 0 -l 127.0.0.1 -p 11811`). Across hosts, put
     the server host's address below on every host. The domain id does not
     separate runs here: one server per run.
     roundup-launch --discovery-server does all of this itself (it starts the
     server and sets ROS_DISCOVERY_SERVER for every process), so this file is
     for processes started by hand or by systemd (deploy/README.md).
     Use: networks without multicast, many hosts, or >~100 participants. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="roundup_discovery_client" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
