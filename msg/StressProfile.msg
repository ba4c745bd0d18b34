# Predicted stress in the soil on a depth x lateral-offset grid under one running gear, or under
# the whole vehicle with all running gears superposed on one soil volume.

# Name of the running gear, or "vehicle" for the superposed profile.
string name

# Depths of the grid rows below the soil surface (m, positive down).
float64[] depths

# Lateral offsets of the grid columns relative to the running gear's centreline (m, positive
# left); for "vehicle", relative to the vehicle's centreline.
float64[] lateral_offsets

# Vertical stress sigma_z, row-major: index = i_depth * len(lateral_offsets) + i_lateral (Pa).
float64[] vertical_stress

# Mean normal stress (sigma_x + sigma_y + sigma_z) / 3 on the same grid and layout (Pa).
float64[] mean_normal_stress

# Concentration factor v of the Frohlich propagation used (dimensionless; 3 is Boussinesq).
float64 concentration_factor
