# Vertical load on one running gear (a wheel or a crawler track) at one instant, with its static
# part and each dynamic transfer kept apart: total = static_load + drawbar_transfer +
# longitudinal_transfer + lateral_transfer + vertical_transfer.

uint8 WHEEL=0
uint8 TRACK=1

# Name of the running gear as in the vehicle description, e.g. "rear_left".
string name

# WHEEL or TRACK.
uint8 kind

# Static vertical load from the masses of tractor and implement at rest (N).
float64 static_load

# Load transfer by the drawbar pull / hitch force and its line of action (N).
float64 drawbar_transfer

# Load transfer by longitudinal acceleration (pitch inertia) (N).
float64 longitudinal_transfer

# Load transfer by lateral acceleration (roll inertia) (N).
float64 lateral_transfer

# Load change by vertical acceleration (N).
float64 vertical_transfer

# Total vertical load on the running gear (N).
float64 total_load

# Shift of the load resultant across the running gear's width under lateral acceleration
# (m, positive toward the vehicle's left).
float64 lateral_shift
