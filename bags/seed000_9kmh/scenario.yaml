format: 1
name: seed000_9kmh
description: the same at 9 km/h
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only seed000_9kmh
seed: 5003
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
duration_s: 24.87
cruise_speed_mps: 2.5
distance_m: 39.35
gauge_passes_s:
  rear_left: 17.565
  rear_right: 17.565
  front_left: 16.425
  front_right: 16.425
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
  start_error_m: 0.1066
  gauges:
    gauge_10cm_inner:
      action_factor: 1.165
      lateral_error_m: -0.0209
      depth_error_m: 0.0034
      along_error_m: -0.0462
      zero_offset_pa: -755.1
      kt_factor: 0.9116
      peak_true_stress_pa: 73943.4
      peak_published_stress_pa: 75228.8
    gauge_10cm_mid:
      action_factor: 1.2583
      lateral_error_m: 0.0347
      depth_error_m: 0.02
      along_error_m: 0.0929
      zero_offset_pa: 760.8
      kt_factor: 1.0446
      peak_true_stress_pa: 120481.1
      peak_published_stress_pa: 134253.0
    gauge_10cm_outer:
      action_factor: 1.1786
      lateral_error_m: -0.0171
      depth_error_m: -0.0019
      along_error_m: 0.0398
      zero_offset_pa: -1474.1
      kt_factor: 1.0516
      peak_true_stress_pa: 98205.0
      peak_published_stress_pa: 100586.9
    gauge_20cm_inner:
      action_factor: 1.1178
      lateral_error_m: 0.0047
      depth_error_m: 0.0085
      along_error_m: -0.0108
      zero_offset_pa: 664.3
      kt_factor: 0.9619
      peak_true_stress_pa: 67761.8
      peak_published_stress_pa: 67424.3
    gauge_20cm_mid:
      action_factor: 1.1026
      lateral_error_m: 0.0281
      depth_error_m: -0.0015
      along_error_m: 0.0203
      zero_offset_pa: 2320.4
      kt_factor: 0.9658
      peak_true_stress_pa: 94476.5
      peak_published_stress_pa: 93618.2
    gauge_20cm_outer:
      action_factor: 1.2759
      lateral_error_m: 0.013
      depth_error_m: 0.0089
      along_error_m: 0.0309
      zero_offset_pa: 444.0
      kt_factor: 1.0946
      peak_true_stress_pa: 62085.4
      peak_published_stress_pa: 69712.9
    gauge_30cm_inner:
      action_factor: 1.2161
      lateral_error_m: 0.0075
      depth_error_m: -0.02
      along_error_m: 0.0306
      zero_offset_pa: -2147.4
      kt_factor: 1.138
      peak_true_stress_pa: 56498.6
      peak_published_stress_pa: 58219.7
    gauge_30cm_mid:
      action_factor: 1.2081
      lateral_error_m: 0.0094
      depth_error_m: -0.0136
      along_error_m: 0.047
      zero_offset_pa: -1003.8
      kt_factor: 1.1406
      peak_true_stress_pa: 70325.6
      peak_published_stress_pa: 73757.6
    gauge_30cm_outer:
      action_factor: 1.1185
      lateral_error_m: 0.0158
      depth_error_m: -0.0062
      along_error_m: -0.0042
      zero_offset_pa: -1645.5
      kt_factor: 0.9951
      peak_true_stress_pa: 50820.4
      peak_published_stress_pa: 48083.1
  faults: []
topics:
  /vehicle/imu:
    type: sensor_msgs/msg/Imu
    count: 2488
    rate_hz: 100.0
  /vehicle/ground_speed:
    type: geometry_msgs/msg/TwistStamped
    count: 249
    rate_hz: 10.0
  /vehicle/hitch_force:
    type: geometry_msgs/msg/WrenchStamped
    count: 249
    rate_hz: 10.0
  /vehicle/tire_pressure:
    type: sensor_msgs/msg/FluidPressure
    count: 100
    rate_hz: 1.0
  /soil/earth_pressure:
    type: soilcomp_ros/msg/EarthPressureScan
    count: 622
    rate_hz: 25.0
