"""Sensor readings in the sensor's frame to the vehicle body frame (no ROS).

The IMU box's frame and mounting come from the vehicle description (physics.vehicle.Mount):
a box turned on its bracket measures the specific force along its own axes, and a box away
from the body origin adds the centripetal acceleration of its lever arm while the vehicle
turns. REP 103 axes: x forward, y left, z up.
"""
from __future__ import annotations


def body_specific_force(mount, accel, angular_velocity) -> tuple[float, float, float]:
    """Return the specific force at the body origin in body axes (m/s2).

    ``a_body = R a_box - w x (w x r)``, with R the box-to-body rotation, w = R w_box the
    angular velocity in body axes (rad/s) and r the box's position in the body frame (m). The
    tangential term dw/dt x r is left out: one IMU sample gives no angular acceleration, and
    for a tractor turning at field speeds it is a small fraction of the centripetal term.

    Parameters
    ----------
    mount : Mount
        The box's frame, position and orientation.
    accel : sequence of float
        Specific force along the box's axes, gravity included (REP 145), m/s2.
    angular_velocity : sequence of float
        Angular velocity about the box's axes, rad/s.
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = mount.rotation
    ax, ay, az = accel
    wx, wy, wz = angular_velocity
    a = (r00 * ax + r01 * ay + r02 * az, r10 * ax + r11 * ay + r12 * az,
         r20 * ax + r21 * ay + r22 * az)
    w = (r00 * wx + r01 * wy + r02 * wz, r10 * wx + r11 * wy + r12 * wz,
         r20 * wx + r21 * wy + r22 * wz)
    rx, ry, rz = mount.position_m
    # w x r, then w x (w x r)
    cx, cy, cz = w[1] * rz - w[2] * ry, w[2] * rx - w[0] * rz, w[0] * ry - w[1] * rx
    centripetal = (w[1] * cz - w[2] * cy, w[2] * cx - w[0] * cz, w[0] * cy - w[1] * cx)
    return (a[0] - centripetal[0], a[1] - centripetal[1], a[2] - centripetal[2])
