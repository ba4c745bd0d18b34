"""Vertical load on every running gear from one instant of readings (seed 000 eq. 5-8, 16-17).

The vehicle is a rigid body on its gears (quasi-static d'Alembert balance of seed 000 eq. 5 with
the angular acceleration neglected). Gear loads follow a plane ``F_i = w_i (a + b x_i) + r_i c
y_i`` (rigid frame on equally stiff gears; ``r_i = 0`` on a pendulum axle, which carries no roll
moment), whose three coefficients the vertical force and the pitch and roll moments fix. For two
axles this is the statically determinate axle-load split. When all gears share one x (two
crawler tracks) the pitch moment moves the load resultant along the tracks instead
(``longitudinal_shift_m``, the eccentricity of seed 001 Fig. 1), and seed 002's tool load shift
enters through the hitch force and its line of action.

Each external action gives one load vector, kept apart in :class:`GearLoads`.
Sign conventions: accelerations are kinematic (without gravity, docs/design.md); the drawbar
pull ``drawbar_force_n`` pulls the tractor rearward, ``drawbar_vertical_n`` pushes the hitch
down.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from soilcomp_ros.physics.vehicle import Vehicle, Wheel

G_MPS2 = 9.80665
"""Standard gravity, m/s2."""


@dataclass(frozen=True)
class Readings:
    """One instant of sensor readings (SI).

    Parameters
    ----------
    speed_mps : float
        Forward speed, m/s.
    accel_x_mps2, accel_y_mps2, accel_z_mps2 : float
        Kinematic accelerations of the vehicle (x forward, y left, z up, gravity removed), m/s2.
    drawbar_force_n : float
        Horizontal drawbar/hook pull acting rearward on the tractor, N.
    drawbar_vertical_n : float
        Vertical hitch force acting downward on the tractor, N.
    inflation_pa : Mapping[str, float]
        Measured inflation pressure per gear name, Pa; gears missing here use their nominal.
    """

    speed_mps: float = 0.0
    accel_x_mps2: float = 0.0
    accel_y_mps2: float = 0.0
    accel_z_mps2: float = 0.0
    drawbar_force_n: float = 0.0
    drawbar_vertical_n: float = 0.0
    inflation_pa: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("speed_mps", "accel_x_mps2", "accel_y_mps2", "accel_z_mps2",
                     "drawbar_force_n", "drawbar_vertical_n"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value!r}")
        if self.speed_mps < 0:
            raise ValueError(f"speed_mps must be >= 0, got {self.speed_mps!r}")
        if self.accel_z_mps2 <= -G_MPS2:
            raise ValueError(f"accel_z_mps2 must be > -g, got {self.accel_z_mps2!r}")
        for gear, pressure in self.inflation_pa.items():
            if not (math.isfinite(pressure) and pressure > 0):
                raise ValueError(f"inflation_pa[{gear!r}] must be finite and > 0, "
                                 f"got {pressure!r}")


@dataclass(frozen=True)
class GearLoads:
    """Vertical loads per gear, in gear order (N), split by cause.

    Attributes
    ----------
    names : tuple of str
        Gear names.
    static_n : ndarray
        Weight of tractor and carried implement.
    drawbar_n : ndarray
        Transfer by the hitch force (pull and vertical component, along its line of action).
    longitudinal_n, lateral_n, vertical_n : ndarray
        Transfers by the x, y and z accelerations.
    total_n : ndarray
        Sum of the above, N.
    lateral_shift_m : ndarray
        Shift of the load resultant across each gear, + toward the vehicle's left, m.
    longitudinal_shift_m : ndarray
        Shift of the load resultant along each gear, + forward, m (non-zero only when the
        gears share one x, as two crawler tracks do).
    """

    names: tuple[str, ...]
    static_n: np.ndarray
    drawbar_n: np.ndarray
    longitudinal_n: np.ndarray
    lateral_n: np.ndarray
    vertical_n: np.ndarray
    total_n: np.ndarray
    lateral_shift_m: np.ndarray
    longitudinal_shift_m: np.ndarray


class LoadDistribution:
    """Precomputed load split of a vehicle; call it with readings for :class:`GearLoads`.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle; its gear geometry fixes the distribution matrix once.
    """

    def __init__(self, vehicle: Vehicle) -> None:
        self.vehicle = vehicle
        x = np.array([g.x_m for g in vehicle.gears])
        y = np.array([g.y_m for g in vehicle.gears])
        roll = np.array([not (isinstance(g, Wheel) and g.pendulum_axle)
                         for g in vehicle.gears], dtype=float)
        self._x = x
        self._pitch_by_gears = bool(np.ptp(x) > 1e-9)
        ones = np.ones_like(x)
        if self._pitch_by_gears:
            basis = np.column_stack([ones, x, roll * y])
            constraints = np.column_stack([ones, x, y])
        else:
            basis = np.column_stack([ones, roll * y])
            constraints = np.column_stack([ones, y])
        system = constraints.T @ basis
        if abs(np.linalg.det(system)) < 1e-12 * max(1.0, np.abs(system).max() ** 2):
            raise ValueError(f"gears of {vehicle.name!r} cannot carry the roll moment "
                             "(all on pendulum axles or on one line)")
        self._gain = basis @ np.linalg.inv(system)
        self._lever = np.array([g.lateral_lever_m for g in vehicle.gears])
        implement = vehicle.implement
        self._m_impl = implement.carried_mass_kg if implement else 0.0
        self._x_impl = implement.x_m if implement else 0.0
        mass_height = vehicle.mass_kg * vehicle.cog_height_m
        self._mass_height = mass_height + (self._m_impl * implement.height_m if implement else 0)
        self._mass = vehicle.total_mass_kg
        self._hitch = vehicle.hitch

    def _actions(self, readings: Readings) -> np.ndarray:
        """Return the vertical force, pitch and roll moment per cause, shape (3, 5).

        Rows: Fz, sum F x, sum F y (N, N m, N m); columns: static, drawbar, longitudinal,
        lateral, vertical.
        """
        ax, ay, az = readings.accel_x_mps2, readings.accel_y_mps2, readings.accel_z_mps2
        pull, push = readings.drawbar_force_n, readings.drawbar_vertical_n
        if self._hitch is None and (pull or push):
            raise ValueError(f"vehicle {self.vehicle.name!r} has no hitch but drawbar forces "
                             f"were given ({pull!r}, {push!r} N)")
        hitch_x = self._hitch.x_m if self._hitch else 0.0
        hitch_z = self._hitch.height_m if self._hitch else 0.0
        m, mi, xi = self._mass, self._m_impl, self._x_impl
        return np.array([
            [m * G_MPS2, push, 0.0, 0.0, m * az],
            [mi * G_MPS2 * xi, push * hitch_x - pull * hitch_z, -self._mass_height * ax,
             0.0, mi * az * xi],
            [0.0, 0.0, 0.0, -self._mass_height * ay, 0.0],
        ])

    def __call__(self, readings: Readings) -> GearLoads:
        """Split the loads for one instant of readings (seed 000 eq. 5, 16).

        Parameters
        ----------
        readings : Readings
            Accelerations (m/s2) and hitch forces (N).

        Returns
        -------
        GearLoads
            Per-gear loads, N, and load-resultant shifts, m.
        """
        unknown = set(readings.inflation_pa) - set(self.vehicle.gear_names)
        if unknown:
            raise ValueError(f"inflation_pa names unknown gears {sorted(unknown)}; "
                             f"gears are {self.vehicle.gear_names}")
        actions = self._actions(readings)
        rows = actions if self._pitch_by_gears else actions[[0, 2]]
        parts = self._gain @ rows
        total = parts.sum(axis=1)
        lifted = total <= 0
        if lifted.any():
            name = self.vehicle.gear_names[int(np.argmax(lifted))]
            raise ValueError(f"gear {name!r} lifts off: total load {total[lifted][0]:.0f} N "
                             "(readings outside the rigid-body model)")
        fz = actions[0].sum()
        # lateral ground force shared in proportion to load; its couple about the axle
        # moves the resultant opposite to the kinematic acceleration (seed 000 4.3.3)
        lateral_shift = -self._lever * self._mass * readings.accel_y_mps2 / fz
        if self._pitch_by_gears:
            longitudinal_shift = np.zeros_like(total)
        else:
            longitudinal_shift = np.full_like(total, actions[1].sum() / fz - self._x[0])
        return GearLoads(self.vehicle.gear_names, parts[:, 0], parts[:, 1], parts[:, 2],
                         parts[:, 3], parts[:, 4], total, lateral_shift, longitudinal_shift)


def gear_loads(vehicle: Vehicle, readings: Readings) -> GearLoads:
    """Compute the loads per running gear (seed 000 eq. 5, 16); see `LoadDistribution`.

    Parameters
    ----------
    vehicle : Vehicle
        Vehicle description.
    readings : Readings
        One instant of readings.

    Returns
    -------
    GearLoads
        Loads per gear, N, split by cause.
    """
    return LoadDistribution(vehicle)(readings)
