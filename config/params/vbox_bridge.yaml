# vbox_bridge: GNSS/IMU box of the RACELOGIC VBOX kind (`vbox_bridge --help` lists everything).
vbox_bridge:
  ros__parameters:
    source: can                 # 'can' (VBOX CAN output, vbox.dbc) or 'nmea' (serial)
    can_interface: socketcan
    can_channel: can0
    can_bitrate: 0              # bit/s; 0 keeps the interface's setting (ip link ... bitrate 500000)
    serial_port: /dev/ttyUSB0   # for source 'nmea'
    serial_baud: 115200         # bit/s
    frame_id: base_link
    imu_frame_id: imu_link
    max_speed_mps: 30.0         # m/s, plausibility limit
    max_accel_mps2: 50.0        # m/s2 per axis
    max_rate_radps: 10.0        # rad/s per axis
    timeout_s: 1.0              # s without a valid sample -> device WARN
    queue_size: 1000
