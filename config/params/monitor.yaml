# Parameters of the estimation chain (dynamics, stress, comparator), read by both starters
# (launch/monitor.launch.py and `soilcomp monitor`) through config/graph.yaml.
# `/**` sets the model once for all three nodes so that they describe one machine on one soil.
/**:
  ros__parameters:
    vehicle_config: vehicles/seed000_tractor.yaml   # relative to the package's config/
    soil_config: soils/seed000_black_soil.yaml
    contact_model: keller                           # keller | paper
    concentration_factor: 0.0                       # 0: the soil description's v
    cone_index: 0.0                                 # Pa, only for contact_model: paper
    risk_classes: terranimo                         # terranimo | horn_fleige
    contact_cell: 0.02      # m: tire contact cells (0.01 gives the same stress below 5 cm)
    depth_step: 0.05        # m: profile depths 0, 0.05 ... 1 m (0.025 doubles the stress work)
    risk_min_depth: 0.3     # m: the subsoil below the plough layer, which tillage loosens
    lossless: false         # true for replay as fast as possible: reliable keep-all QoS
dynamics:
  ros__parameters:
    frame_id: base_link
    publish_rate: 10.0          # Hz of sample time; 0: on every IMU sample
    imu_timeout: 0.5            # s
    speed_timeout: 1.0          # s
    hitch_timeout: 1.0          # s
    tire_pressure_timeout: 5.0  # s
    max_acceleration: 20.0      # m/s^2
    max_speed: 15.0             # m/s
    max_hitch_force: 300000.0   # N
    ambient_pressure: 101325.0  # Pa, subtracted from the absolute FluidPressure
    min_tire_pressure: 20000.0  # Pa, inflation (gauge) pressure
    max_tire_pressure: 1000000.0  # Pa
comparator:
  ros__parameters:
    gauge_layout: fields/seed000_gauges.yaml   # "" when no gauges are buried
    agreement_window: 2.0                      # m along the track around the gauges
