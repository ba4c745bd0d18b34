# Loads on all running gears of the vehicle at one instant.

# header.stamp: stamp of the sensor sample that caused this estimate; frame_id: vehicle base frame.
std_msgs/Header header

# One entry per running gear, in the order of the vehicle description.
RunningGearLoad[] gears

# True when an input was missing, stale or out of range and the estimate used fallbacks.
bool degraded

# Why the output is degraded; empty when it is not.
string degraded_reason
