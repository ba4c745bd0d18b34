# Contact patch of one running gear on the soil.

# Name of the running gear, e.g. "rear_left".
string gear_name

# Model that produced the patch: "keller" (Keller 2005) or "paper" (seed 000 eq. 20) for a tire,
# "track" for a crawler track, "lifted" for a gear off the ground.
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

# Why the contact model was used outside the range its authors fitted it to, and how it was
# extended (e.g. a very light wheel); empty when the patch lies within that range.
string extrapolated

# Shift of the load resultant along the patch from its centre (m, positive forward): the
# eccentricity of a crawler track under hook pull; 0 for wheels.
float64 longitudinal_shift

# The discretised vertical load the stress is summed from (seed 000 eq. 21): square cells of
# side cell_size (m) centred at (i * cell_size, j * cell_size) in the patch frame (x forward,
# y left, origin at the patch centre), -half_cells_x <= i <= half_cells_x and
# -half_cells_y <= j <= half_cells_y. cell_load holds the load of each cell (N), x-major:
# index (i + half_cells_x) * (2 * half_cells_y + 1) + (j + half_cells_y). Zero outside the patch;
# the cells sum to load.
float64 cell_size
uint32 half_cells_x
uint32 half_cells_y
float64[] cell_load
