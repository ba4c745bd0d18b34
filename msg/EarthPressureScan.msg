# One scan of buried earth-pressure gauges: every gauge a collector (a VTN-416-kind
# vibrating-wire data logger, or any other total-pressure cell logger) read at one instant,
# converted to stress by seed 000 eq. 22 where it is vibrating-wire. The arrays are parallel:
# entry i of each belongs to gauge gauge_ids[i]. The comparator publishes its predictions at
# the gauges in the same form (frequency and temperature NaN).

# header.stamp: time of the scan; header.frame_id: frame of the field set-up the gauges'
# positions refer to (the gauge layout's frame).
std_msgs/Header header

# Gauge identifiers, unique within the field set-up (they match the calibrations in config/).
string[] gauge_ids

# Depth of each gauge below the undisturbed soil surface (m, positive down).
float64[] depths

# Lateral position of each gauge relative to the centreline of the tire or track that passes
# over it (m, positive toward the vehicle's left, REP 103).
float64[] lateral_offsets

# Vertical compressive stress (Pa, positive in compression), measured or predicted.
float64[] stress

# Raw vibrating-wire frequency (Hz); NaN for gauges that are not vibrating-wire, and for
# predictions.
float64[] frequency

# Gauge temperature (degC); NaN when not measured.
float64[] temperature
