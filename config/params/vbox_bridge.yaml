# Parameters of vbox_bridge (`vbox_bridge --help` tells what it reads and publishes): their
# defaults, written from the table in soilcomp_ros/pipeline/params.py (`python -m
# soilcomp_ros.pipeline.params vbox_bridge`). Copy the file to set the device and the frames of a
# machine.
'/**/vbox_bridge':
  ros__parameters:
    # python-can interface (socketcan, pcan, kvaser, virtual, ...)
    can_interface: socketcan
    # python-can channel of the bus (a local CAN device)
    can_channel: can0
    # bus bit rate for interfaces that set it; 0 keeps the interface's configuration [bit/s]
    can_bitrate: 0
    # input: the box's CAN output or NMEA 0183 over serial_port (one of: can, nmea)
    source: can
    # serial device (or pyserial URL) of the sensor; for VBOX source 'nmea' and gauge
    #   transport 'rtu'
    serial_port: /dev/ttyUSB0
    # serial bit rate [bit/s]
    serial_baud: 115200
    # frame of vehicle/imu: the box's IMU, whose mounting the vehicle description gives
    frame_id: imu_link
    # frame of vehicle/fix, vehicle/heading and vehicle/ground_speed: the GNSS antenna
    gnss_frame_id: gnss_link
    # expected IMU rate (0: not checked) [Hz]
    imu_rate: 100.0
    # IMU older than this is stale [s]
    imu_timeout: 0.5
    # expected ground-speed rate (0: not checked) [Hz]
    speed_rate: 10.0
    # ground speed older than this is stale (taken as 0) [s]
    speed_timeout: 1.0
    # expected GNSS fix rate (0: not checked) [Hz]
    fix_rate: 10.0
    # no accepted GNSS fix for this long is STALE [s]
    fix_timeout: 1.0
    # relative deviation of an input's rate from its expected rate that is still OK
    rate_tolerance: 0.2
    # largest plausible ground speed [m/s]
    max_speed: 20.0
    # largest plausible |acceleration| per axis [m/s^2]
    max_acceleration: 20.0
    # largest plausible |angular rate| per axis [rad/s]
    max_angular_rate: 10.0
    # a fix with a larger horizontal dilution of precision is refused
    max_hdop: 5.0
    # user equivalent range error (1 sigma) of the receiver: horizontal sigma = HDOP x uere,
    #   vertical 2 x HDOP x uere (4 m: standalone GPS; about 0.02 m: RTK fixed) [m]
    uere: 4.0
    # slowest speed whose course over ground is taken as the heading; below it the last
    #   heading is held [m/s]
    heading_min_speed: 0.5
    # records buffered between the reader thread and the executor; the oldest is dropped
    #   when full
    queue_size: 1000
