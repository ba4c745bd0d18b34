format: 1
name: seed000_6kmh
description: the same at 6 km/h, with GNSS fix and heading
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only seed000_6kmh
seed: 5002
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
duration_s: 28.78
cruise_speed_mps: 1.6667
distance_m: 35.878
gauge_passes_s:
  rear_left: 22.743
  rear_right: 22.743
  front_left: 21.033
  front_right: 21.033
inputs:
  draught_n: 25801.3
  hitch_down_n: 5160.3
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
  start_error_m: 0.0337
  gauges:
    gauge_10cm_inner:
      action_factor: 1.1332
      lateral_error_m: 0.0073
      depth_error_m: 0.0079
      along_error_m: -0.0456
      zero_offset_pa: -854.9
      kt_factor: 1.0471
      peak_true_stress_pa: 94882.1
      peak_published_stress_pa: 99929.8
    gauge_10cm_mid:
      action_factor: 1.1215
      lateral_error_m: -0.0012
      depth_error_m: 0.0124
      along_error_m: -0.0485
      zero_offset_pa: 1715.6
      kt_factor: 1.0852
      peak_true_stress_pa: 129654.9
      peak_published_stress_pa: 137618.6
    gauge_10cm_outer:
      action_factor: 1.1464
      lateral_error_m: -0.0193
      depth_error_m: 0.0008
      along_error_m: -0.0091
      zero_offset_pa: 493.0
      kt_factor: 0.9928
      peak_true_stress_pa: 104339.2
      peak_published_stress_pa: 112823.2
    gauge_20cm_inner:
      action_factor: 1.15
      lateral_error_m: 0.0277
      depth_error_m: -0.02
      along_error_m: -0.0263
      zero_offset_pa: -115.3
      kt_factor: 1.1979
      peak_true_stress_pa: 83415.8
      peak_published_stress_pa: 89065.2
    gauge_20cm_mid:
      action_factor: 1.1326
      lateral_error_m: 0.0027
      depth_error_m: 0.0094
      along_error_m: -0.0486
      zero_offset_pa: 1513.2
      kt_factor: 0.9107
      peak_true_stress_pa: 94486.5
      peak_published_stress_pa: 102256.0
    gauge_20cm_outer:
      action_factor: 1.2856
      lateral_error_m: -0.0138
      depth_error_m: 0.0191
      along_error_m: -0.0172
      zero_offset_pa: 151.5
      kt_factor: 0.872
      peak_true_stress_pa: 70406.0
      peak_published_stress_pa: 84914.2
    gauge_30cm_inner:
      action_factor: 1.2042
      lateral_error_m: -0.0035
      depth_error_m: -0.0106
      along_error_m: 0.0342
      zero_offset_pa: 1450.5
      kt_factor: 0.9539
      peak_true_stress_pa: 54332.8
      peak_published_stress_pa: 63345.8
    gauge_30cm_mid:
      action_factor: 1.2673
      lateral_error_m: 0.0082
      depth_error_m: 0.0021
      along_error_m: 0.0765
      zero_offset_pa: -1275.0
      kt_factor: 0.9895
      peak_true_stress_pa: 68752.5
      peak_published_stress_pa: 80759.6
    gauge_30cm_outer:
      action_factor: 1.1408
      lateral_error_m: -0.0265
      depth_error_m: 0.002
      along_error_m: 0.0161
      zero_offset_pa: 1855.5
      kt_factor: 1.1086
      peak_true_stress_pa: 57446.8
      peak_published_stress_pa: 63586.6
  faults: []
topics:
  /vehicle/imu:
    type: sensor_msgs/msg/Imu
    count: 2879
    rate_hz: 100.0
  /vehicle/ground_speed:
    type: geometry_msgs/msg/TwistStamped
    count: 288
    rate_hz: 10.0
  /vehicle/hitch_force:
    type: geometry_msgs/msg/WrenchStamped
    count: 288
    rate_hz: 10.0
  /vehicle/tire_pressure:
    type: sensor_msgs/msg/FluidPressure
    count: 115
    rate_hz: 1.0
  /soil/earth_pressure:
    type: soilcomp_ros/msg/EarthPressureScan
    count: 720
    rate_hz: 25.0
  /vehicle/fix:
    type: sensor_msgs/msg/NavSatFix
    count: 288
    rate_hz: 10.0
  /vehicle/heading:
    type: geometry_msgs/msg/QuaternionStamped
    count: 255
    rate_hz: 10.0
