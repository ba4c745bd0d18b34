format: 1
name: seed000_liftoff
description: 'a heavy rear-mounted implement (45 kN down on the lower links) at high draught (48 kN)
  unloads the front axle to lift-off: the front wheels carry 0-1 kN and leave the ground with the
  draught''s wander, while each rear tire carries about 65 kN'
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only seed000_liftoff
seed: 5009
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
  draught_n: 48000.0
  hitch_down_n: 45000.0
  inflation_pa:
    rear_left: 180000.0
    rear_right: 180000.0
    front_left: 160000.0
    front_right: 160000.0
  side_slope_deg: 0.0
  manoeuvre: cruise
expected_risk: high_risk
expected_risk_per_gear:
  rear_left: high_risk
  rear_right: high_risk
  front_left: no_risk
  front_right: no_risk
expected_worst_ratio: 1.279
risk_class_margin: 0.1627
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
  start_error_m: -0.179
  gauges:
    gauge_10cm_inner:
      action_factor: 1.2565
      lateral_error_m: -0.0047
      depth_error_m: 0.0122
      along_error_m: -0.0762
      zero_offset_pa: 2389.3
      kt_factor: 0.8852
      peak_true_stress_pa: 147844.1
      peak_published_stress_pa: 177230.5
    gauge_10cm_mid:
      action_factor: 1.2551
      lateral_error_m: 0.0061
      depth_error_m: -0.0015
      along_error_m: -0.0214
      zero_offset_pa: 2510.5
      kt_factor: 1.1507
      peak_true_stress_pa: 226851.7
      peak_published_stress_pa: 270865.4
    gauge_10cm_outer:
      action_factor: 1.2786
      lateral_error_m: -0.0005
      depth_error_m: -0.0025
      along_error_m: -0.0412
      zero_offset_pa: 1212.5
      kt_factor: 0.8841
      peak_true_stress_pa: 158426.3
      peak_published_stress_pa: 191641.2
    gauge_20cm_inner:
      action_factor: 1.2106
      lateral_error_m: 0.0363
      depth_error_m: 0.0118
      along_error_m: -0.0429
      zero_offset_pa: 2558.1
      kt_factor: 0.8938
      peak_true_stress_pa: 134608.0
      peak_published_stress_pa: 155426.7
    gauge_20cm_mid:
      action_factor: 1.1777
      lateral_error_m: 0.012
      depth_error_m: -0.0098
      along_error_m: 0.0897
      zero_offset_pa: 478.6
      kt_factor: 0.9445
      peak_true_stress_pa: 173505.6
      peak_published_stress_pa: 192952.0
    gauge_20cm_outer:
      action_factor: 1.2661
      lateral_error_m: 0.0152
      depth_error_m: -0.0173
      along_error_m: 0.029
      zero_offset_pa: 3000.0
      kt_factor: 0.8721
      peak_true_stress_pa: 116595.0
      peak_published_stress_pa: 141943.2
    gauge_30cm_inner:
      action_factor: 1.2418
      lateral_error_m: 0.0045
      depth_error_m: 0.0167
      along_error_m: -0.1
      zero_offset_pa: -35.9
      kt_factor: 1.0672
      peak_true_stress_pa: 91534.5
      peak_published_stress_pa: 107051.5
    gauge_30cm_mid:
      action_factor: 1.2019
      lateral_error_m: -0.0257
      depth_error_m: -0.02
      along_error_m: -0.0292
      zero_offset_pa: 1013.2
      kt_factor: 0.8818
      peak_true_stress_pa: 128991.4
      peak_published_stress_pa: 147069.5
    gauge_30cm_outer:
      action_factor: 1.1991
      lateral_error_m: -0.0082
      depth_error_m: 0.0012
      along_error_m: -0.0456
      zero_offset_pa: -3000.0
      kt_factor: 0.8738
      peak_true_stress_pa: 96206.5
      peak_published_stress_pa: 105199.4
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
