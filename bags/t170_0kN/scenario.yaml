format: 1
name: t170_0kN
description: T-170 crawler idle (0 kN on the hook) at 5 km/h over gauges at 20, 50 and 80 cm under
  its left track (seed 001 Table 1)
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only t170_0kN
seed: 5007
vehicle_config: vehicles/t170_crawler.yaml
soil_config: soils/seed000_black_soil.yaml
gauge_layout: fields/t170_gauges.yaml
parameters:
  contact_model: keller
  concentration_factor: 0.0
  cone_index: 0.0
  risk_classes: terranimo
  contact_cell: 0.02
  depth_step: 0.05
  risk_min_depth: 0.3
start_time_ns: 1750000000000000000
duration_s: 32.21
cruise_speed_mps: 1.3889
distance_m: 35.534
gauge_passes_s:
  left_track: 25.455
  right_track: 25.455
inputs:
  draught_n: 0.0
  hitch_down_n: 0.0
  inflation_pa: {}
  side_slope_deg: 0.0
  manoeuvre: cruise
expected_risk: no_risk
expected_risk_per_gear:
  left_track: no_risk
  right_track: no_risk
expected_worst_ratio: 0.4577
risk_class_margin: 0.0847
expected_risk_fraction:
  no_risk: 1.0
  risk: 0.0
  high_risk: 0.0
truth:
  concentration_factor: 2.5
  bekker_factor: 0.8
  speed_effect_per_kmh: 0.02
  load_fluctuation: 0.04
  response_lag_s: 0.1
  start_error_m: -0.0539
  gauges:
    gauge_20cm_mid:
      action_factor: 1.1422
      lateral_error_m: -0.012
      depth_error_m: 0.0124
      along_error_m: 0.0365
      zero_offset_pa: -1969.0
      kt_factor: 0.9685
      peak_true_stress_pa: 53692.9
      peak_published_stress_pa: 56795.0
    gauge_50cm_mid:
      action_factor: 1.1675
      lateral_error_m: -0.0094
      depth_error_m: -0.0012
      along_error_m: 0.0987
      zero_offset_pa: -1756.9
      kt_factor: 1.0374
      peak_true_stress_pa: 26844.1
      peak_published_stress_pa: 28690.5
    gauge_80cm_mid:
      action_factor: 1.2858
      lateral_error_m: 0.0214
      depth_error_m: -0.0023
      along_error_m: -0.036
      zero_offset_pa: -1509.1
      kt_factor: 0.9176
      peak_true_stress_pa: 15367.8
      peak_published_stress_pa: 17859.9
  faults: []
topics:
  /vehicle/imu:
    type: sensor_msgs/msg/Imu
    count: 3222
    rate_hz: 100.0
  /vehicle/ground_speed:
    type: geometry_msgs/msg/TwistStamped
    count: 322
    rate_hz: 10.0
  /vehicle/hitch_force:
    type: geometry_msgs/msg/WrenchStamped
    count: 322
    rate_hz: 10.0
  /soil/earth_pressure:
    type: soilcomp_ros/msg/EarthPressureScan
    count: 805
    rate_hz: 25.0
