format: 1
name: seed000_3kmh
description: seed 000 tractor with the deep loosener at 3 km/h over the left-rear-tire gauges (seed
  000 sec. 4.3.2, Table 2)
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only seed000_3kmh
seed: 5001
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
  start_error_m: -0.1224
  gauges:
    gauge_10cm_inner:
      action_factor: 1.2527
      lateral_error_m: -0.0246
      depth_error_m: 0.0026
      along_error_m: -0.0832
      zero_offset_pa: -861.1
      kt_factor: 1.1556
      peak_true_stress_pa: 88675.7
      peak_published_stress_pa: 110601.3
    gauge_10cm_mid:
      action_factor: 1.1371
      lateral_error_m: -0.0093
      depth_error_m: 0.0103
      along_error_m: -0.0355
      zero_offset_pa: 926.4
      kt_factor: 1.0094
      peak_true_stress_pa: 151010.5
      peak_published_stress_pa: 172527.0
    gauge_10cm_outer:
      action_factor: 1.2067
      lateral_error_m: -0.0163
      depth_error_m: -0.0109
      along_error_m: -0.0197
      zero_offset_pa: -1173.8
      kt_factor: 0.8997
      peak_true_stress_pa: 124434.9
      peak_published_stress_pa: 149924.9
    gauge_20cm_inner:
      action_factor: 1.2184
      lateral_error_m: 0.0141
      depth_error_m: 0.0013
      along_error_m: 0.0583
      zero_offset_pa: -766.2
      kt_factor: 0.8055
      peak_true_stress_pa: 84372.7
      peak_published_stress_pa: 102052.6
    gauge_20cm_mid:
      action_factor: 1.2837
      lateral_error_m: -0.0133
      depth_error_m: -0.0012
      along_error_m: 0.008
      zero_offset_pa: 735.3
      kt_factor: 1.1689
      peak_true_stress_pa: 111725.7
      peak_published_stress_pa: 144455.9
    gauge_20cm_outer:
      action_factor: 1.1817
      lateral_error_m: 0.0064
      depth_error_m: -0.0074
      along_error_m: -0.0077
      zero_offset_pa: -1363.9
      kt_factor: 0.9939
      peak_true_stress_pa: 78860.1
      peak_published_stress_pa: 91793.9
    gauge_30cm_inner:
      action_factor: 1.2307
      lateral_error_m: 0.0124
      depth_error_m: -0.0134
      along_error_m: 0.0482
      zero_offset_pa: -3000.0
      kt_factor: 0.8902
      peak_true_stress_pa: 64849.5
      peak_published_stress_pa: 76936.6
    gauge_30cm_mid:
      action_factor: 1.2204
      lateral_error_m: 0.0391
      depth_error_m: -0.0105
      along_error_m: -0.0421
      zero_offset_pa: -587.5
      kt_factor: 1.1745
      peak_true_stress_pa: 79409.0
      peak_published_stress_pa: 96276.2
    gauge_30cm_outer:
      action_factor: 1.222
      lateral_error_m: 0.0216
      depth_error_m: -0.0018
      along_error_m: -0.0424
      zero_offset_pa: -141.2
      kt_factor: 0.9285
      peak_true_stress_pa: 55752.2
      peak_published_stress_pa: 67784.3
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
