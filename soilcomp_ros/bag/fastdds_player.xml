<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS defaults for the bag player: reliable writers send heartbeats every 10 ms (default
     3 s) so that lossless replay, which waits for acknowledgements, is not held up. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="soilcomp_bag_player" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
