# Compaction risk of the vehicle at one instant: predicted stress against soil strength.

# header.stamp: stamp of the stress profiles that caused this verdict; frame_id: vehicle base frame.
std_msgs/Header header

# Overall verdict (name "overall"): the worst of the running gears and the vehicle profile.
RiskAssessment overall

# One verdict per running gear, in the order of the vehicle description.
RiskAssessment[] gears

# Depths of the soil-strength profile used (m, positive down).
float64[] strength_depths

# Precompression stress Pc at those depths (Pa).
float64[] precompression_stress

# Name of the risk classes used, e.g. "terranimo" (0.5 and 1.1 x Pc) or "horn_fleige".
string risk_classes

# True when the inputs behind this verdict were degraded.
bool degraded

# Why the output is degraded; empty when it is not.
string degraded_reason
