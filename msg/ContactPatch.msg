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
