# gauge_bridge: VTN-416-kind vibrating-wire collector over Modbus (`gauge_bridge --help`).
gauge_bridge:
  ros__parameters:
    layout_file: fields/seed000_gauges.yaml   # relative to the package's config/
    transport: tcp              # 'tcp' or 'rtu'
    host: 192.168.1.100         # collector or RS485-to-Ethernet gateway
    port: 502
    serial_port: /dev/ttyUSB0   # for transport 'rtu'
    serial_baud: 115200         # bit/s; 9 channels every 40 ms need >= 38400
    device_id: 1
    period_s: 0.04              # s, seed 000: 40 ms
    modbus_timeout_s: 0.5
    min_frequency_hz: 300.0
    max_frequency_hz: 7000.0
    min_stress_pa: -100000.0
    max_stress_pa: 2000000.0
    timeout_s: 1.0
    queue_size: 1000
