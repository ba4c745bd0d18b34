"""Vertical load on every running gear from one instant of readings (seed 000 eq. 5-8, 16-17).

The vehicle is a rigid body on its gears (quasi-static d'Alembert balance of seed 000 eq. 5 with
the angular acceleration neglected). Gear loads follow a plane ``F_i = w_i (a + b x_i) + r_i c
y_i`` (rigid frame on equally stiff gears; ``r_i = 0`` on a pendulum axle, which carries no roll
moment), whose three coefficients the vertical force and the pitch and roll moments fix. For two
axles this is the statically determinate axle-load split. When all gears share one x (two
crawler tracks) the pitch moment moves the load resultant along the tracks instead
(``longitudinal_shift_m``, the eccentricity of seed 001 Fig. 1), and seed 002's tool load shift
enters through the hitch force and its line of action.

A gear the plane would load with zero or less is lifted off: it carries nothing, and the split
is solved again over the gears left on the ground (:meth:`LoadDistribution.__call__`), so the
total vertical force is always carried in full.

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
        Shift of the load resultant across each gear, + toward the vehicle's left, m (0 for a
        lifted gear).
    longitudinal_shift_m : ndarray
        Shift of the load resultant along each gear, + forward, m (non-zero only when the
        gears share one x, as two crawler tracks do; 0 for a lifted gear).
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

    @property
    def lifted(self) -> np.ndarray:
        """Per gear, True if it is lifted off (carries no load), bool array."""
        return self.total_n <= 0.0


class LoadDistribution:
    """Precomputed load split of a vehicle; call it with readings for :class:`GearLoads`.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle; its gear geometry fixes the distribution matrix once.
    """

    def __init__(self, vehicle: Vehicle) -> None:
        self.vehicle = vehicle
        self._x = np.array([g.x_m for g in vehicle.gears])
        self._y = np.array([g.y_m for g in vehicle.gears])
        self._roll = np.array([not (isinstance(g, Wheel) and g.pendulum_axle)
                               for g in vehicle.gears], dtype=float)
        self._pitch_by_gears = _spread(self._x)
        self._gain, rows = self._gain_over(np.ones(self._x.size, dtype=bool))
        if 2 not in rows:
            raise ValueError(f"gears of {vehicle.name!r} cannot carry the roll moment "
                             "(all on pendulum axles or on one line)")
        self._lever = np.array([g.lateral_lever_m for g in vehicle.gears])
        implement = vehicle.implement
        self._m_impl = implement.carried_mass_kg if implement else 0.0
        self._x_impl = implement.x_m if implement else 0.0
        mass_height = vehicle.mass_kg * vehicle.cog_height_m
        self._mass_height = mass_height + (self._m_impl * implement.height_m if implement else 0)
        self._mass = vehicle.total_mass_kg
        self._hitch = vehicle.hitch

    def _gain_over(self, on_ground: np.ndarray) -> tuple[np.ndarray, list[int]]:
        """Return the gain from actions to the loads of the gears ``on_ground``, and its rows.

        The loads follow the plane ``w (a + b x) + r c y`` over those gears, fixed by the
        vertical force and the moments they can carry: the pitch moment when they span more
        than one x (and the vehicle's gears do: otherwise it moves the resultant along the
        tracks), the roll moment when some of them carry roll and the system is regular.
        ``rows`` lists the rows of :meth:`_actions` the gain takes (0 force, 1 pitch, 2 roll).
        """
        x, y, roll = self._x[on_ground], self._y[on_ground], self._roll[on_ground]
        terms = [(np.ones_like(x), np.ones_like(x), 0)]
        if self._pitch_by_gears and _spread(x):
            terms.append((x, x, 1))
        for extra in ([(roll * y, y, 2)], []):
            basis, constraints, rows = zip(*terms, *extra, strict=True)
            basis, constraints = np.column_stack(basis), np.column_stack(constraints)
            system = constraints.T @ basis
            if abs(np.linalg.det(system)) >= 1e-12 * max(1.0, np.abs(system).max() ** 2):
                break
        return basis @ np.linalg.inv(system), list(rows)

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

        Lift-off: a gear the rigid-body split loads with zero or less (a front axle unloaded
        by draught and a heavy mounted implement, a wheel on the inside of a sharp turn)
        touches the ground no more. It carries nothing in every cause, and the split is
        solved again over the gears left on the ground (:meth:`_gain_over`), repeated until
        none of them is loaded negatively. The total vertical force is conserved; a moment
        those gears cannot carry (the pitch moment once the front axle is off, the rear axle
        alone sharing one x) is no longer balanced: the vehicle pitches or rolls onto them,
        the quasi-static balance of seed 000 eq. 5 with zero angular acceleration no longer
        holds for it.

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
        fz = actions[0].sum()
        if not fz > 0.0:
            raise ValueError(f"the gears of {self.vehicle.name!r} carry a vertical force of "
                             f"{fz:.0f} N: the vehicle is off the ground (readings outside "
                             "the rigid-body model)")
        parts = self._gain @ actions[[0, 1, 2] if self._pitch_by_gears else [0, 2]]
        total = parts.sum(axis=1)
        on_ground = total > 0.0
        while not on_ground.all():
            gain, rows = self._gain_over(on_ground)
            parts = np.zeros_like(parts)
            parts[on_ground] = gain @ actions[rows]
            total = parts.sum(axis=1)
            if (total[on_ground] > 0.0).all():
                break
            on_ground &= total > 0.0
        # lateral ground force shared in proportion to load; its couple about the axle
        # moves the resultant opposite to the kinematic acceleration (seed 000 4.3.3)
        lateral_shift = np.where(on_ground,
                                 -self._lever * self._mass * readings.accel_y_mps2 / fz, 0.0)
        longitudinal_shift = np.zeros_like(total)
        if not self._pitch_by_gears:
            longitudinal_shift[on_ground] = actions[1].sum() / fz - self._x[0]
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


def _spread(x: np.ndarray) -> bool:
    """Whether positions ``x`` (m) span more than one point."""
    return bool(np.ptp(x) > 1e-9)
