format: 1
name: seed000_overload
description: 'overloaded and under-inflated: an implement ~3 t heavier than configured (30 kN down
  on the load pins), deeper work (30 kN draught), all tires at 0.8 bar, across a 10 deg side slope
  with the gauged left side down'
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only seed000_overload
seed: 5006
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
duration_s: 45.93
cruise_speed_mps: 0.8333
distance_m: 33.794
gauge_passes_s:
  rear_left: 40.362
  rear_right: 40.362
  front_left: 36.942
  front_right: 36.942
inputs:
  draught_n: 30000.0
  hitch_down_n: 36000.0
  inflation_pa:
    rear_left: 80000.0
    rear_right: 80000.0
    front_left: 80000.0
    front_right: 80000.0
  side_slope_deg: 10.0
  manoeuvre: cruise
expected_risk: high_risk
expected_risk_per_gear:
  rear_left: high_risk
  rear_right: risk
  front_left: no_risk
  front_right: no_risk
expected_worst_ratio: 1.1865
risk_class_margin: 0.0786
expected_risk_fraction:
  no_risk: 0.0
  risk: 0.0
  high_risk: 1.0
truth:
  concentration_factor: 2.5
  bekker_factor: 0.8
  speed_effect_per_kmh: 0.02
  load_fluctuation: 0.04
  response_lag_s: 0.1
  start_error_m: -0.1808
  gauges:
    gauge_10cm_inner:
      action_factor: 1.1344
      lateral_error_m: -0.0049
      depth_error_m: -0.0108
      along_error_m: -0.0372
      zero_offset_pa: -619.6
      kt_factor: 0.9238
      peak_true_stress_pa: 19296.5
      peak_published_stress_pa: 21242.3
    gauge_10cm_mid:
      action_factor: 1.2454
      lateral_error_m: 0.0088
      depth_error_m: -0.0008
      along_error_m: -0.1
      zero_offset_pa: 2307.5
      kt_factor: 1.0937
      peak_true_stress_pa: 125070.4
      peak_published_stress_pa: 158122.6
    gauge_10cm_outer:
      action_factor: 1.2047
      lateral_error_m: -0.004
      depth_error_m: 0.0142
      along_error_m: -0.0144
      zero_offset_pa: -808.4
      kt_factor: 1.1254
      peak_true_stress_pa: 269663.4
      peak_published_stress_pa: 323832.7
    gauge_20cm_inner:
      action_factor: 1.1095
      lateral_error_m: 0.035
      depth_error_m: -0.0007
      along_error_m: -0.0259
      zero_offset_pa: 3000.0
      kt_factor: 0.9469
      peak_true_stress_pa: 49203.1
      peak_published_stress_pa: 57753.6
    gauge_20cm_mid:
      action_factor: 1.1769
      lateral_error_m: -0.0149
      depth_error_m: 0.0034
      along_error_m: 0.092
      zero_offset_pa: -1391.9
      kt_factor: 0.9817
      peak_true_stress_pa: 104000.5
      peak_published_stress_pa: 120833.7
    gauge_20cm_outer:
      action_factor: 1.2249
      lateral_error_m: -0.0038
      depth_error_m: -0.0088
      along_error_m: -0.0123
      zero_offset_pa: -164.1
      kt_factor: 0.947
      peak_true_stress_pa: 184759.9
      peak_published_stress_pa: 226288.3
    gauge_30cm_inner:
      action_factor: 1.1444
      lateral_error_m: 0.0114
      depth_error_m: 0.019
      along_error_m: -0.1
      zero_offset_pa: 949.5
      kt_factor: 1.1566
      peak_true_stress_pa: 47452.7
      peak_published_stress_pa: 55059.3
    gauge_30cm_mid:
      action_factor: 1.1829
      lateral_error_m: 0.0238
      depth_error_m: 0.0105
      along_error_m: -0.001
      zero_offset_pa: -888.5
      kt_factor: 0.8134
      peak_true_stress_pa: 99100.2
      peak_published_stress_pa: 116765.1
    gauge_30cm_outer:
      action_factor: 1.1717
      lateral_error_m: -0.0057
      depth_error_m: -0.0046
      along_error_m: -0.0287
      zero_offset_pa: -859.2
      kt_factor: 0.9288
      peak_true_stress_pa: 122770.1
      peak_published_stress_pa: 143411.0
  faults: []
topics:
  /vehicle/imu:
    type: sensor_msgs/msg/Imu
    count: 4594
    rate_hz: 100.0
  /vehicle/ground_speed:
    type: geometry_msgs/msg/TwistStamped
    count: 460
    rate_hz: 10.0
  /vehicle/hitch_force:
    type: geometry_msgs/msg/WrenchStamped
    count: 459
    rate_hz: 10.0
  /vehicle/tire_pressure:
    type: sensor_msgs/msg/FluidPressure
    count: 184
    rate_hz: 1.0
  /soil/earth_pressure:
    type: soilcomp_ros/msg/EarthPressureScan
    count: 1148
    rate_hz: 25.0
