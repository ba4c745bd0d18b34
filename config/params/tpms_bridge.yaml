# Parameters of tpms_bridge (`tpms_bridge --help` tells what it reads and publishes): their
# defaults, written from the table in soilcomp_ros/pipeline/params.py (`python -m
# soilcomp_ros.pipeline.params tpms_bridge`). Copy the file to set the device and the frames of a
# machine.
'/**/tpms_bridge':
  ros__parameters:
    # python-can interface (socketcan, pcan, kvaser, virtual, ...)
    can_interface: socketcan
    # python-can channel of the bus (a local CAN device)
    can_channel: can0
    # bus bit rate for interfaces that set it; 0 keeps the interface's configuration [bit/s]
    can_bitrate: 0
    # frame of each TPMS tire index 0, 1, 2, ...: the running-gear name of the vehicle
    #   description; '' leaves an index unused
    tire_names: [front_left, front_right, rear_left, rear_right]
    # atmospheric pressure: inflation (gauge) pressure = FluidPressure (absolute) minus
    #   this; the TPMS bridge adds the same value [Pa]
    ambient_pressure: 101325.0
    # smallest plausible inflation pressure [Pa]
    min_tire_pressure: 20000.0
    # largest plausible inflation pressure [Pa]
    max_tire_pressure: 1000000.0
    # expected tire-pressure rate per tire (0: not checked) [Hz]
    tire_pressure_rate: 1.0
    # tire pressure older than this is stale (nominal inflation used) [s]
    tire_pressure_timeout: 5.0
    # relative deviation of an input's rate from its expected rate that is still OK
    rate_tolerance: 0.2
    # records buffered between the reader thread and the executor; the oldest is dropped
    #   when full
    queue_size: 1000
