# Parameters of gauge_bridge (`gauge_bridge --help` tells what it reads and publishes): their
# defaults, written from the table in soilcomp_ros/pipeline/params.py (`python -m
# soilcomp_ros.pipeline.params gauge_bridge`). Copy the file to set the device and the frames of a
# machine.
'/**/gauge_bridge':
  ros__parameters:
    # field set-up of the buried gauges (relative to config/); empty: no gauges
    gauge_layout: fields/seed000_gauges.yaml
    # frame of soil/earth_pressure; empty: the field set-up's name
    frame_id: ''
    # Modbus transport: TCP, or RTU over RS485 (serial_port) (one of: tcp, rtu)
    transport: tcp
    # collector (or RS485 gateway) address for transport 'tcp'; must be set
    host: ''
    # Modbus TCP port
    port: 502
    # serial device (or pyserial URL) of the sensor; for VBOX source 'nmea' and gauge
    #   transport 'rtu'
    serial_port: /dev/ttyUSB0
    # serial bit rate [bit/s]
    serial_baud: 115200
    # Modbus device (slave) id of the collector
    device_id: 1
    # poll period (seed 000 sampled every 40 ms) [s]
    period: 0.04
    # Modbus response timeout [s]
    modbus_timeout: 0.5
    # largest advance of the collector's scan counter between two scans read that passes
    #   (25: 1 s of 40 ms scans)
    max_counter_step: 25
    # lowest valid wire frequency [Hz]
    min_frequency: 300.0
    # highest valid wire frequency [Hz]
    max_frequency: 7000.0
    # lowest plausible gauge stress (drift below zero) [Pa]
    min_stress: -100000.0
    # highest plausible gauge stress [Pa]
    max_stress: 2000000.0
    # expected scan rate of the gauge collector (0: not checked) [Hz]
    gauge_rate: 25.0
    # a gauge with no reading for this long is STALE [s]
    gauge_timeout: 2.0
    # relative deviation of an input's rate from its expected rate that is still OK
    rate_tolerance: 0.2
    # records buffered between the reader thread and the executor; the oldest is dropped
    #   when full
    queue_size: 1000
