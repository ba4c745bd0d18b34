# tpms_bridge: TPMS frames 0x4F0 over CAN (`tpms_bridge --help` lists everything).
tpms_bridge:
  ros__parameters:
    can_interface: socketcan
    can_channel: can0
    can_bitrate: 0
    # running-gear name (config/vehicles/seed000_tractor.yaml) of TPMS tire index 0, 1, 2, 3
    tire_names: [front_left, front_right, rear_left, rear_right]
    ambient_pressure_pa: 101325.0   # Pa, added to the gauge reading: FluidPressure is absolute
    min_pressure_pa: 20000.0        # Pa gauge, plausibility limits
    max_pressure_pa: 600000.0
    timeout_s: 5.0                  # s; TPMS sensors report slowly (about 1 Hz per tire)
    queue_size: 1000
