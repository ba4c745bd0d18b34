format: 1
name: seed000_faults
description: 'the 6 km/h run with sensor faults: a 1 s burst of NaN IMU samples, one tire-pressure
  frame out of range, a hitch sample stamped 2.5 s early, and a gauge that dies mid-run'
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only seed000_faults
seed: 5010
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
  start_error_m: -0.001
  gauges:
    gauge_10cm_inner:
      action_factor: 1.1731
      lateral_error_m: -0.0105
      depth_error_m: 0.0007
      along_error_m: -0.024
      zero_offset_pa: 645.2
      kt_factor: 0.9076
      peak_true_stress_pa: 89272.9
      peak_published_stress_pa: 99389.6
    gauge_10cm_mid:
      action_factor: 1.1203
      lateral_error_m: 0.0068
      depth_error_m: -0.0004
      along_error_m: -0.0064
      zero_offset_pa: 2016.4
      kt_factor: 1.1864
      peak_true_stress_pa: 139771.2
      peak_published_stress_pa: 149251.9
    gauge_10cm_outer:
      action_factor: 1.1338
      lateral_error_m: -0.0102
      depth_error_m: 0.0011
      along_error_m: -0.0349
      zero_offset_pa: 2422.9
      kt_factor: 0.8013
      peak_true_stress_pa: 102280.9
      peak_published_stress_pa: 111451.4
    gauge_20cm_inner:
      action_factor: 1.2037
      lateral_error_m: -0.0233
      depth_error_m: 0.0007
      along_error_m: -0.0632
      zero_offset_pa: 13.0
      kt_factor: 0.8485
      peak_true_stress_pa: 64296.6
      peak_published_stress_pa: 72887.4
    gauge_20cm_mid:
      action_factor: 1.1398
      lateral_error_m: 0.0067
      depth_error_m: 0.0008
      along_error_m: -0.0735
      zero_offset_pa: -965.4
      kt_factor: 0.8422
      peak_true_stress_pa: 101287.9
      peak_published_stress_pa: 107249.8
    gauge_20cm_outer:
      action_factor: 1.2375
      lateral_error_m: -0.0067
      depth_error_m: 0.0152
      along_error_m: -0.0482
      zero_offset_pa: 1852.4
      kt_factor: 0.8973
      peak_true_stress_pa: 71465.8
      peak_published_stress_pa: 84691.0
    gauge_30cm_inner:
      action_factor: 1.225
      lateral_error_m: 0.0139
      depth_error_m: -0.0084
      along_error_m: -0.0043
      zero_offset_pa: -1216.7
      kt_factor: 0.9161
      peak_true_stress_pa: 59381.3
      peak_published_stress_pa: 67350.7
    gauge_30cm_mid:
      action_factor: 1.2779
      lateral_error_m: 0.0205
      depth_error_m: 0.0121
      along_error_m: 0.0393
      zero_offset_pa: 2298.6
      kt_factor: 0.9513
      peak_true_stress_pa: 68697.6
      peak_published_stress_pa: 84948.2
    gauge_30cm_outer:
      action_factor: 1.1574
      lateral_error_m: 0.0206
      depth_error_m: -0.0058
      along_error_m: 0.0865
      zero_offset_pa: -2683.9
      kt_factor: 0.9648
      peak_true_stress_pa: 52227.2
      peak_published_stress_pa: 53934.0
  faults:
  - - imu_nan
    - 8.0
    - 1.0
  - - tire_glitch
    - 12.0
    - rear_left
    - 5000000.0
  - - hitch_back
    - 15.0
    - 2.5
  - - gauge_dies
    - 14.0
    - gauge_30cm_outer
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
