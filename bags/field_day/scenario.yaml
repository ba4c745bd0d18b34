format: 1
name: field_day
description: 'seed 000 tractor with the deep loosener on a field: five 50 m passes at 5.4 km/h with
  headland turns (implement lifted), the third partly over the first, the fifth on the first''s track,
  an 8 s GNSS outage in the third'
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only field_day
seed: 5011
vehicle_config: vehicles/seed000_tractor.yaml
soil_config: soils/seed000_black_soil.yaml
gauge_layout: ''
parameters:
  contact_model: keller
  concentration_factor: 0.0
  cone_index: 0.0
  risk_classes: terranimo
  contact_cell: 0.02
  depth_step: 0.05
  risk_min_depth: 0.3
start_time_ns: 1750000000000000000
duration_s: 210.39
cruise_speed_mps: 1.5
distance_m: 305.27
gauge_passes_s: {}
inputs:
  draught_n: 21130.0
  hitch_down_n: 4226.0
  inflation_pa:
    rear_left: 180000.0
    rear_right: 180000.0
    front_left: 160000.0
    front_right: 160000.0
  side_slope_deg: 0.0
  manoeuvre: cruise
expected_risk: risk
expected_risk_per_gear:
  rear_left: risk
  rear_right: risk
  front_left: no_risk
  front_right: no_risk
expected_worst_ratio: 0.7774
risk_class_margin: 0.2933
expected_risk_fraction:
  no_risk: 0.0
  risk: 1.0
  high_risk: 0.0
truth:
  concentration_factor: 2.5
  bekker_factor: 0.8
  speed_effect_per_kmh: 0.02
  load_fluctuation: 0.04
  response_lag_s: 0.1
  start_error_m: 0.0
  gauges: {}
  faults: []
topics:
  /vehicle/imu:
    type: sensor_msgs/msg/Imu
    count: 21040
    rate_hz: 100.0
  /vehicle/ground_speed:
    type: geometry_msgs/msg/TwistStamped
    count: 2104
    rate_hz: 10.0
  /vehicle/hitch_force:
    type: geometry_msgs/msg/WrenchStamped
    count: 2104
    rate_hz: 10.0
  /vehicle/tire_pressure:
    type: sensor_msgs/msg/FluidPressure
    count: 842
    rate_hz: 1.0
  /vehicle/fix:
    type: sensor_msgs/msg/NavSatFix
    count: 2024
    rate_hz: 10.0
  /vehicle/heading:
    type: geometry_msgs/msg/QuaternionStamped
    count: 1991
    rate_hz: 10.0
