# Seed 000 field set-up (section 4.2.2, Figures 12-14, 16): vibrating-wire earth-pressure gauges
# read by a VTN-416 collector every 40 ms. From the paper: three gauges at each of 10, 20 and
# 30 cm depth, "because of the large tire width", measuring under the inner, middle and outer
# side of the LEFT REAR tire (480/80R46, 0.48 m wide); they were buried in grooves dug from one
# pit at the edge of the working path. Loaded by soilcomp_ros.physics.gauge.load_gauge_layout.
#
# NOT in the paper, assumed (plausible values):
# - lateral offsets of the three measuring lines: +-1/3 of the tire width from the centreline;
#   the tire is on the vehicle's left, so "inner" (toward the vehicle centreline) is -y
#   (REP 103: + left) and "outer" is +y;
# - one cross-section 30 m after the start of the run;
# - collector channels 1-9;
# - calibration constants of seed 000 eq. 22, P = K (f^2 - f0^2) + Kt (T - T0), in the paper's
#   units: K in MPa/Hz^2, Kt in MPa/degC. Values of a typical 1 MPa vibrating-wire cell
#   (f0 about 1.8 kHz, full scale near 2.6 kHz: K = 1 MPa / (2600^2 - 1800^2) Hz^2 = 2.8e-7
#   MPa/Hz^2; Kt about -0.12 kPa/degC), varied per gauge as individual calibration sheets are.
#   Replace them with the calibration sheets of the real gauges.
name: seed000_left_rear
gear: rear_left
along_track: "30 m"
lines:
  inner: "-0.16 m"
  mid: "0 m"
  outer: "0.16 m"
gauges:
  - {id: gauge_10cm_inner, channel: 1, line: inner, depth: "10 cm",
     k_mpa_per_hz2: 2.84e-7, f0_hz: 1812.4, kt_mpa_per_degc: -1.2e-4, t0_degc: 20.0}
  - {id: gauge_10cm_mid, channel: 2, line: mid, depth: "10 cm",
     k_mpa_per_hz2: 2.79e-7, f0_hz: 1796.8, kt_mpa_per_degc: -1.1e-4, t0_degc: 20.0}
  - {id: gauge_10cm_outer, channel: 3, line: outer, depth: "10 cm",
     k_mpa_per_hz2: 2.91e-7, f0_hz: 1830.2, kt_mpa_per_degc: -1.3e-4, t0_degc: 20.0}
  - {id: gauge_20cm_inner, channel: 4, line: inner, depth: "20 cm",
     k_mpa_per_hz2: 2.76e-7, f0_hz: 1788.5, kt_mpa_per_degc: -1.2e-4, t0_degc: 20.0}
  - {id: gauge_20cm_mid, channel: 5, line: mid, depth: "20 cm",
     k_mpa_per_hz2: 2.88e-7, f0_hz: 1821.9, kt_mpa_per_degc: -1.0e-4, t0_degc: 20.0}
  - {id: gauge_20cm_outer, channel: 6, line: outer, depth: "20 cm",
     k_mpa_per_hz2: 2.82e-7, f0_hz: 1804.3, kt_mpa_per_degc: -1.4e-4, t0_degc: 20.0}
  - {id: gauge_30cm_inner, channel: 7, line: inner, depth: "30 cm",
     k_mpa_per_hz2: 2.95e-7, f0_hz: 1842.7, kt_mpa_per_degc: -1.2e-4, t0_degc: 20.0}
  - {id: gauge_30cm_mid, channel: 8, line: mid, depth: "30 cm",
     k_mpa_per_hz2: 2.73e-7, f0_hz: 1779.1, kt_mpa_per_degc: -1.1e-4, t0_degc: 20.0}
  - {id: gauge_30cm_outer, channel: 9, line: outer, depth: "30 cm",
     k_mpa_per_hz2: 2.86e-7, f0_hz: 1815.6, kt_mpa_per_degc: -1.3e-4, t0_degc: 20.0}
