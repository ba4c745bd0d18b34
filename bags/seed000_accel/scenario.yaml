format: 1
name: seed000_accel
description: 3 km/h, then longitudinal acceleration rising 0 -> 0.2 m/s2 while both axles pass the
  gauges (seed 000 Table 3)
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only seed000_accel
seed: 5004
vehicle_config: vehicles/seed000_tractor.yaml
soil_config: soils/seed000_black_soil.yaml
gauge_layout: fields/seed000_gauges.yaml
parameters:
  contact_model: keller
  concentration_factor: 0.0
  cone_index: 0.0
  risk_classes: terranimo
  contact_cell: 0.02
  depth_step: 0.05
  risk_min_depth: 0.3
start_time_ns: 1750000000000000000
duration_s: 45.1
cruise_speed_mps: 0.8333
distance_m: 34.482
gauge_passes_s:
  rear_left: 39.727
  rear_right: 39.727
  front_left: 36.925
  front_right: 36.925
inputs:
  draught_n: 25801.3
  hitch_down_n: 5160.3
  inflation_pa:
    rear_left: 180000.0
    rear_right: 180000.0
    front_left: 160000.0
    front_right: 160000.0
  side_slope_deg: 0.0
  manoeuvre: accelerate
expected_risk: risk
expected_risk_per_gear:
  rear_left: risk
  rear_right: risk
  front_left: no_risk
  front_right: no_risk
expected_worst_ratio: 0.788
risk_class_margin: 0.2837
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
  start_error_m: 0.1857
  gauges:
    gauge_10cm_inner:
      action_factor: 1.2752
      lateral_error_m: 0.0165
      depth_error_m: -0.0027
      along_error_m: 0.0383
      zero_offset_pa: 982.0
      kt_factor: 1.0078
      peak_true_stress_pa: 115505.1
      peak_published_stress_pa: 143653.4
    gauge_10cm_mid:
      action_factor: 1.2194
      lateral_error_m: 0.0097
      depth_error_m: 0.0098
      along_error_m: 0.0215
      zero_offset_pa: -802.3
      kt_factor: 1.0512
      peak_true_stress_pa: 144993.1
      peak_published_stress_pa: 171072.4
    gauge_10cm_outer:
      action_factor: 1.2762
      lateral_error_m: -0.0094
      depth_error_m: 0.0138
      along_error_m: 0.0583
      zero_offset_pa: 956.1
      kt_factor: 0.9277
      peak_true_stress_pa: 104961.2
      peak_published_stress_pa: 131256.5
    gauge_20cm_inner:
      action_factor: 1.1436
      lateral_error_m: 0.013
      depth_error_m: -0.002
      along_error_m: -0.1
      zero_offset_pa: -1791.4
      kt_factor: 0.9904
      peak_true_stress_pa: 82419.2
      peak_published_stress_pa: 90226.8
    gauge_20cm_mid:
      action_factor: 1.2034
      lateral_error_m: 0.0064
      depth_error_m: 0.0103
      along_error_m: 0.0719
      zero_offset_pa: 1091.6
      kt_factor: 1.194
      peak_true_stress_pa: 103878.7
      peak_published_stress_pa: 122383.0
    gauge_20cm_outer:
      action_factor: 1.1944
      lateral_error_m: 0.0142
      depth_error_m: 0.0021
      along_error_m: 0.0356
      zero_offset_pa: -1651.3
      kt_factor: 1.188
      peak_true_stress_pa: 71384.8
      peak_published_stress_pa: 80772.3
    gauge_30cm_inner:
      action_factor: 1.213
      lateral_error_m: -0.0044
      depth_error_m: -0.0174
      along_error_m: -0.0707
      zero_offset_pa: 446.2
      kt_factor: 1.1839
      peak_true_stress_pa: 60435.8
      peak_published_stress_pa: 71811.7
    gauge_30cm_mid:
      action_factor: 1.2652
      lateral_error_m: -0.0044
      depth_error_m: -0.0106
      along_error_m: -0.0387
      zero_offset_pa: 75.8
      kt_factor: 0.9443
      peak_true_stress_pa: 78927.6
      peak_published_stress_pa: 97873.7
    gauge_30cm_outer:
      action_factor: 1.256
      lateral_error_m: -0.0052
      depth_error_m: 0.0151
      along_error_m: -0.0123
      zero_offset_pa: 1102.7
      kt_factor: 1.0113
      peak_true_stress_pa: 57047.8
      peak_published_stress_pa: 70771.9
  faults: []
topics:
  /vehicle/imu:
    type: sensor_msgs/msg/Imu
    count: 4511
    rate_hz: 100.0
  /vehicle/ground_speed:
    type: geometry_msgs/msg/TwistStamped
    count: 451
    rate_hz: 10.0
  /vehicle/hitch_force:
    type: geometry_msgs/msg/WrenchStamped
    count: 451
    rate_hz: 10.0
  /vehicle/tire_pressure:
    type: sensor_msgs/msg/FluidPressure
    count: 181
    rate_hz: 1.0
  /soil/earth_pressure:
    type: soilcomp_ros/msg/EarthPressureScan
    count: 1128
    rate_hz: 25.0
