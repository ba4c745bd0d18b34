format: 1
name: seed000_lateral
description: '6 km/h weaving: +-0.04 m/s2 lateral acceleration (seed 000 Table 4), then a +-0.3 m/s2
  swing of opposite sign under the front and the rear axle as they pass the gauges (sec. 4.3.3)'
synthesized: true
generator: python -m soilcomp_ros.bag.synthesize --out bags/ --only seed000_lateral
seed: 5005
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
  manoeuvre: weave
expected_risk: risk
expected_risk_per_gear:
  rear_left: risk
  rear_right: risk
  front_left: no_risk
  front_right: no_risk
expected_worst_ratio: 0.8
risk_class_margin: 0.2727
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
  start_error_m: -0.0555
  gauges:
    gauge_10cm_inner:
      action_factor: 1.2187
      lateral_error_m: -0.0249
      depth_error_m: -0.0079
      along_error_m: -0.0411
      zero_offset_pa: 3000.0
      kt_factor: 0.8676
      peak_true_stress_pa: 57148.3
      peak_published_stress_pa: 68383.2
    gauge_10cm_mid:
      action_factor: 1.263
      lateral_error_m: 0.0131
      depth_error_m: 0.0084
      along_error_m: -0.1
      zero_offset_pa: 182.4
      kt_factor: 1.1247
      peak_true_stress_pa: 135189.8
      peak_published_stress_pa: 160471.3
    gauge_10cm_outer:
      action_factor: 1.1732
      lateral_error_m: -0.0232
      depth_error_m: 0.0187
      along_error_m: -0.0008
      zero_offset_pa: -894.8
      kt_factor: 1.0306
      peak_true_stress_pa: 127088.8
      peak_published_stress_pa: 139256.0
    gauge_20cm_inner:
      action_factor: 1.2196
      lateral_error_m: 0.04
      depth_error_m: 0.0012
      along_error_m: -0.0311
      zero_offset_pa: -1661.3
      kt_factor: 1.1544
      peak_true_stress_pa: 72238.5
      peak_published_stress_pa: 80883.6
    gauge_20cm_mid:
      action_factor: 1.1227
      lateral_error_m: -0.0022
      depth_error_m: -0.0035
      along_error_m: 0.0709
      zero_offset_pa: -155.7
      kt_factor: 1.0418
      peak_true_stress_pa: 100642.3
      peak_published_stress_pa: 106376.0
    gauge_20cm_outer:
      action_factor: 1.1761
      lateral_error_m: 0.0284
      depth_error_m: -0.02
      along_error_m: -0.0843
      zero_offset_pa: 1207.9
      kt_factor: 1.0211
      peak_true_stress_pa: 80002.3
      peak_published_stress_pa: 89544.2
    gauge_30cm_inner:
      action_factor: 1.2517
      lateral_error_m: 0.0144
      depth_error_m: 0.0054
      along_error_m: -0.0074
      zero_offset_pa: -261.6
      kt_factor: 1.1431
      peak_true_stress_pa: 50953.8
      peak_published_stress_pa: 59673.4
    gauge_30cm_mid:
      action_factor: 1.2035
      lateral_error_m: -0.0161
      depth_error_m: -0.02
      along_error_m: 0.0213
      zero_offset_pa: 245.7
      kt_factor: 0.8771
      peak_true_stress_pa: 74786.9
      peak_published_stress_pa: 85864.2
    gauge_30cm_outer:
      action_factor: 1.1314
      lateral_error_m: 0.0354
      depth_error_m: -0.0024
      along_error_m: 0.0329
      zero_offset_pa: 320.0
      kt_factor: 1.0207
      peak_true_stress_pa: 55693.2
      peak_published_stress_pa: 59545.2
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
