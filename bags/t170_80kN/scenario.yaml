format: 1
name: t170_80kN
description: T-170 crawler with 80 kN on the hook (seed 001 Table 1, PTC-12-40 plough) at 5 km/h over
  the same gauges
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only t170_80kN
seed: 5008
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
  draught_n: 80000.0
  hitch_down_n: 0.0
  inflation_pa: {}
  side_slope_deg: 0.0
  manoeuvre: cruise
expected_risk: no_risk
expected_risk_per_gear:
  left_track: no_risk
  right_track: no_risk
expected_worst_ratio: 0.4559
risk_class_margin: 0.0882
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
  start_error_m: 0.0351
  gauges:
    gauge_20cm_mid:
      action_factor: 1.2366
      lateral_error_m: -0.0039
      depth_error_m: 0.0047
      along_error_m: 0.024
      zero_offset_pa: 2020.9
      kt_factor: 1.137
      peak_true_stress_pa: 51511.1
      peak_published_stress_pa: 63613.4
    gauge_50cm_mid:
      action_factor: 1.2477
      lateral_error_m: 0.04
      depth_error_m: -0.0016
      along_error_m: 0.1
      zero_offset_pa: 3000.0
      kt_factor: 1.0238
      peak_true_stress_pa: 24968.9
      peak_published_stress_pa: 33023.4
    gauge_80cm_mid:
      action_factor: 1.2633
      lateral_error_m: 0.0091
      depth_error_m: -0.0158
      along_error_m: -0.0326
      zero_offset_pa: -537.7
      kt_factor: 0.9372
      peak_true_stress_pa: 14830.4
      peak_published_stress_pa: 17789.7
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
