# What would bring the soil under one running gear out of compaction risk (soilcomp/advice).
# SI units; NaN where a value does not apply (a track's inflation, no inflation advice).

# reason: what the advice for the gear is.
uint8 NO_ACTION=0
# a lower pressure within the tire's table lowers the risk level (or brings the tire into it)
uint8 LOWER_INFLATION=1
# no pressure within the table lowers the level: load or timing (below 0.3 m the stress
# follows the wheel load, not the inflation: Arvidsson and Keller 2007)
uint8 INFLATION_CANNOT_HELP=2
# below the table's lowest pressure for its load and speed: raise it
uint8 RAISE_INFLATION=3
# more load than the table carries at any pressure at this speed: load advice only
uint8 TIRE_OVERLOADED=4
# no load/inflation table for the tire: load advice only
uint8 NO_TIRE_DATA=5
# a track: load advice only
uint8 TRACK=6
# off the ground: nothing to advise
uint8 LIFTED=7

# Name of the running gear as in the vehicle description.
string name

# True for a track, false for a tire.
bool is_track

# NO_ACTION ... LIFTED, and why in words where the reason needs it.
uint8 reason
string note

# As it runs: load (N), inflation pressure (Pa), verdict of its own profile (RiskAssessment
# levels), worst sigma_z / Pc and the depth of it (m).
float64 load
float64 inflation
uint8 level
float64 worst_ratio
float64 limiting_depth

# The tire table's admissible inflation at its load and speed (Pa): lowest and highest.
float64 min_inflation
float64 max_inflation

# The pressure of that range with the lowest worst sigma_z / Pc (Pa), the level and ratio it
# gives.
float64 advised_inflation
uint8 advised_level
float64 advised_ratio

# The largest load at which the gear stays at NO_RISK and at RISK at its current inflation (N).
float64 max_load_no_risk
float64 max_load_risk

# Its load (N) and inflation (Pa) under the vehicle's load change to Advice.plan_level (the
# load change of that level; the current load and advised inflation when there is none).
float64 plan_load
float64 plan_inflation
