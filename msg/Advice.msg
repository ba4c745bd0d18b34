# What would bring the soil out of compaction risk, for the machine as it runs: per running gear
# the inflation within its tire table and the largest wheel loads; for the vehicle the level with
# every tire at its advised pressure, the change of the load at one site per level, and the soil
# strength (or the drier soil) needed. Advice only: nothing in soilcomp_ros writes to a vehicle
# bus; a central tire inflation system may subscribe.

# header.stamp: stamp of the contact patches advised on; frame_id: vehicle base frame.
std_msgs/Header header

# The overall verdict as it runs (vehicle profile): RiskAssessment level (NOT_ASSESSED when no
# advice could be given), worst sigma_z / Pc and its depth (m); the risk classes.
uint8 level
float64 worst_ratio
float64 limiting_depth
string risk_classes

# One entry per running gear, in the order of the vehicle description.
GearAdvice[] gears

# The speed the tire tables were read at (m/s), and why when it is not the measured one.
float64 speed
string speed_note

# The overall verdict with every tire at its advised inflation.
uint8 advised_level
float64 advised_ratio

# Where the load change acts ("hitch" or "centre_of_gravity") and what it carries now (N, NaN:
# unknown); the largest change of the vertical load there at which the vehicle is at NO_RISK and
# at RISK (N, negative: take that much off; NaN: none), and why there is none for NO_RISK.
string load_site
float64 site_load
float64 load_change_no_risk
float64 load_change_risk
string load_change_note

# The best level a load change at the site reaches (NO_RISK, else RISK; NOT_ASSESSED: none):
# the level of the gears' plan_load and plan_inflation.
uint8 plan_level

# Pc at limiting_depth now and the least Pc at which the machine as it runs would be at NO_RISK
# (Pa), where Pc comes from ("configured" or the pedotransfer function); where that is a function
# of matric suction, the suction now and the one at which it would be at NO_RISK (Pa, NaN: not
# from suction, or beyond the wilting point), and why there is none.
float64 pc
float64 required_pc
string pc_source
float64 suction
float64 required_suction
string moisture_note

# The advice in plain words, one sentence per line.
string[] summary

# True when the inputs behind this advice were degraded, and why.
bool degraded
string degraded_reason

# Why no advice could be given (the sample was not assessed); empty otherwise.
string not_assessed_reason
