# Seed 001 field set-up (Table 1): soil pressure sensors buried at 20, 50 and 80 cm under the
# track of the T-170M1.03-55 crawler, read while the tractor drives over them without load and
# with 80 kN on the hook. Loaded by soilcomp_ros.physics.gauge.load_gauge_layout.
#
# From the paper: the depths (h = 20, 50, 80 cm) and that the pressure was measured "directly
# by pressure sensors that were placed into the ground" as the track passed (peaks under the
# 1st and 6th support rollers, points A1 and A3 of Table 1).
#
# NOT in the paper, assumed (plausible values):
# - the sensors are vibrating-wire earth-pressure cells read by the same VTN-416-kind collector
#   as in seed 000 (the paper names no sensor type), so seed 000 eq. 22 converts them;
# - all three under the centreline of the LEFT track (line "mid", lateral offset 0);
# - one cross-section 30 m after the start of the run; collector channels 1-3;
# - calibration constants of eq. 22 in the paper's units (K in MPa/Hz^2, Kt in MPa/degC), of a
#   typical 1 MPa cell as in config/fields/seed000_gauges.yaml, varied per gauge.
name: t170_left_track
gear: left_track
along_track: "30 m"
lines:
  mid: "0 m"
gauges:
  - {id: gauge_20cm_mid, channel: 1, line: mid, depth: "20 cm",
     k_mpa_per_hz2: 2.81e-7, f0_hz: 1808.6, kt_mpa_per_degc: -1.2e-4, t0_degc: 20.0}
  - {id: gauge_50cm_mid, channel: 2, line: mid, depth: "50 cm",
     k_mpa_per_hz2: 2.87e-7, f0_hz: 1826.3, kt_mpa_per_degc: -1.1e-4, t0_degc: 20.0}
  - {id: gauge_80cm_mid, channel: 3, line: mid, depth: "80 cm",
     k_mpa_per_hz2: 2.77e-7, f0_hz: 1793.4, kt_mpa_per_degc: -1.3e-4, t0_degc: 20.0}
