# Contact patch of one running gear on the soil.

# Name of the running gear, e.g. "rear_left".
string gear_name

# Model that produced the patch, e.g. "keller2005", "seed000_eq20", "track_linear".
string model

# Contact area (m2).
float64 area

# Contact length along the direction of travel (m).
float64 length

# Contact width across the direction of travel (m).
float64 width

# Mean contact stress: vertical load over contact area (Pa).
float64 mean_stress

# Peak contact stress (Pa).
float64 peak_stress

# Sinkage of the running gear into the soil (m, positive down).
float64 sinkage

# Vertical load carried by the patch (N).
float64 load

# Shift of the load resultant across the patch width (m, positive toward the vehicle's left).
float64 lateral_shift

# Tire inflation pressure the patch was computed with (Pa); NaN for tracks.
float64 inflation_pressure

# Shift of the load resultant along the patch from its centre (m, positive forward): the
# eccentricity of a crawler track under hook pull; 0 for wheels.
float64 longitudinal_shift
