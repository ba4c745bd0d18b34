# Contact patches of all running gears of the vehicle at one instant.

# header.stamp: stamp of the loads that caused this estimate; frame_id: vehicle base frame.
std_msgs/Header header

# One entry per running gear, in the order of the vehicle description.
ContactPatch[] patches

# True when the loads behind these patches were degraded.
bool degraded

# Why the output is degraded; empty when it is not.
string degraded_reason

# Why this sample could not be estimated (its inputs were rejected, or the model failed);
# empty when it was. When set, patches is empty and the comparator publishes a NOT_ASSESSED
# verdict with this reason, so that no sample passes without a verdict.
string not_assessed_reason
