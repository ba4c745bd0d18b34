# One reading of a buried earth-pressure gauge (a vibrating-wire cell of the VTN-416 kind or any
# other total-pressure cell), converted to stress by seed 000 eq. 22 where it is vibrating-wire.

# header.stamp: time of the reading; header.frame_id: frame of the gauge, e.g. "gauge_20cm_mid".
std_msgs/Header header

# Gauge identifier, unique within the field set-up (matches the calibration in config/).
string gauge_id

# Depth of the gauge below the undisturbed soil surface (m, positive down).
float64 depth

# Lateral position of the gauge relative to the centreline of the tire or track that passes
# over it (m, positive toward the vehicle's left, REP 103).
float64 lateral_offset

# Measured vertical compressive stress (Pa, positive in compression).
float64 stress

# Raw vibrating-wire frequency (Hz); NaN for gauges that are not vibrating-wire.
float64 frequency

# Gauge temperature (degC); NaN when not measured.
float64 temperature
