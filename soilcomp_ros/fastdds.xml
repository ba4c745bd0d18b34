<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS defaults for every soilcomp_ros process (graph.use_dds_profile): reliable writers
     send heartbeats every 10 ms instead of every 3 s. A reader acknowledges on a heartbeat, and
     asks again for a sample it lost in transport (a full shared-memory port on a loaded
     machine): lossless replay, which waits for acknowledgements, and the repair of a lost
     sample then take milliseconds, not seconds. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="soilcomp_ros_writers" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
