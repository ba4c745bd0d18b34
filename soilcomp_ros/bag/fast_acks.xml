<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS writers of `soilcomp play --fast` (set in the player's main only): reliable writers
     send heartbeats every 10 ms instead of every 3 s. A reader acknowledges on a heartbeat,
     and the lossless fast playback waits for the acknowledgement of every batch: with the
     default period each batch waits up to 3 s (4,500 messages took 135 s, 45 batches). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="soilcomp_ros_player_writers" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
