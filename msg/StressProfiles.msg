# Stress profiles of all running gears and of the superposed vehicle at one instant.

# header.stamp: stamp of the loads that caused these profiles; frame_id: vehicle base frame.
std_msgs/Header header

# One profile per running gear, in the order of the vehicle description, then "vehicle".
StressProfile[] profiles

# True when the loads behind these profiles were degraded.
bool degraded

# Why the output is degraded; empty when it is not.
string degraded_reason

# Why this sample could not be estimated (its inputs were rejected, or the model failed);
# empty when it was. When set, profiles is empty and the comparator publishes a NOT_ASSESSED
# verdict with this reason, so that no sample passes without a verdict.
string not_assessed_reason
