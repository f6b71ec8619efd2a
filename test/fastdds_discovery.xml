<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS discovery timing of the tests (test/conftest.py points FASTRTPS_DEFAULT_PROFILES_FILE
  here unless it is set already). A participant announces itself 5 times at 100 ms, then
  every 3 s; on a loaded machine the first announcements can go out before the other
  side listens, and the two then find each other only 3 s later. Here: 20 times at 100 ms,
  then every 0.5 s. Only the discovery period changes; QoS, transports and the localhost
  range are what ROS sets.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="giwc_tests_discovery" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>20</count>
              <period><sec>0</sec><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
