# Longitudinal slip of the driven wheels as the GNSS/IMU box reports it (seed 000's "slip
# rate", measured from the wheel speed and the GNSS ground speed).

# header.stamp: reception time of the box's cycle; header.frame_id: vehicle base frame.
std_msgs/Header header

# Slip ratio 1 - v_ground / v_wheel (dimensionless): 0 when rolling freely, towards 1 when
# spinning in place, negative when the wheel is braked faster than it turns.
float64 slip_ratio
