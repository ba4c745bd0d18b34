"""One instant of readings from the sensor samples, guarded (no ROS).

The dynamics node and the offline analysis feed samples in as they arrive; every IMU sample
yields the Readings for the physics core from the other inputs valid at its stamp, with stale
inputs replaced by nominal values and the reason recorded. Conventions are those of the
sensor topics: IMU acceleration includes gravity (REP 145), the hitch force is the implement's
force on the tractor (x forward, z up), tire pressure is absolute (sensor_msgs/FluidPressure).
"""
import bisect
import math
from dataclasses import dataclass

from soilcomp_ros.physics.loads import G_MPS2, Readings
from soilcomp_ros.physics.vehicle import Wheel
from soilcomp_ros.pipeline.frames import body_specific_force
from soilcomp_ros.pipeline.guards import InputGuard, Limits
from soilcomp_ros.pipeline.health import InputHealth


@dataclass(frozen=True)
class InputLimits:
    """Plausible ranges, timeouts and expected rates of the inputs (SI; rates in Hz, 0: any)."""

    imu_timeout_s: float = 0.5
    speed_timeout_s: float = 1.0
    hitch_timeout_s: float = 1.0
    tire_pressure_timeout_s: float = 5.0
    max_acceleration_mps2: float = 20.0
    max_speed_mps: float = 15.0
    max_hitch_force_n: float = 300e3
    ambient_pressure_pa: float = 101325.0
    min_tire_pressure_pa: float = 20e3
    max_tire_pressure_pa: float = 1e6
    backwards_s: float = 0.0
    imu_rate_hz: float = 0.0
    speed_rate_hz: float = 0.0
    hitch_rate_hz: float = 0.0
    tire_pressure_rate_hz: float = 0.0
    rate_tolerance: float = 0.2


@dataclass(frozen=True)
class Rejected:
    """A sample that was dropped, and why; ``stamped`` when its stamp itself was usable."""

    input: str
    reason: str
    stamped: bool = True


class History:
    """Recent values of one input by stamp, for looking up the value valid at a past stamp.

    Topics of different rates need not arrive in stamp order (an executor works down each
    subscription's queue in turn): looking values up by stamp keeps the result the same.
    """

    def __init__(self, size: int = 600):
        self.size = size
        self.stamps, self.values = [], []

    def add(self, stamp_s: float, value) -> None:
        """Insert a value at its stamp (s); a stamp may lag the last within the guard's slack."""
        i = bisect.bisect_right(self.stamps, stamp_s)
        self.stamps.insert(i, stamp_s)
        self.values.insert(i, value)
        if len(self.stamps) > 2 * self.size:
            del self.stamps[:-self.size], self.values[:-self.size]

    def at(self, stamp_s: float):
        """Return (stamp, value) of the latest entry at or before ``stamp_s``, or None."""
        i = bisect.bisect_right(self.stamps, stamp_s)
        return (self.stamps[i - 1], self.values[i - 1]) if i else None

    def clear(self) -> None:
        """Forget every value (the clock was reset)."""
        self.stamps, self.values = [], []


@dataclass
class _Input:
    """One input stream: its guard, health and (except the IMU) its history of values."""

    guard: InputGuard
    health: InputHealth
    history: History | None = None


class ReadingsAssembler:
    """Valid samples of every input; :meth:`imu` turns an IMU sample into Readings.

    Each IMU sample is combined with the ground speed, hitch force and tire pressures valid
    at its stamp; an input with no sample within its timeout before that stamp falls back to
    its nominal value (speed 0, no hitch force, nominal inflation) and the reason is returned.
    Every input keeps an :class:`~soilcomp_ros.pipeline.health.InputHealth` (``health``).

    Parameters
    ----------
    vehicle : Vehicle
        Names the tires whose pressure is expected and their nominal inflation.
    limits : InputLimits
        Plausible ranges, timeouts and expected rates.
    """

    def __init__(self, vehicle, limits: InputLimits = InputLimits()):
        self.limits = limits
        acc = Limits(-limits.max_acceleration_mps2, limits.max_acceleration_mps2)
        force = Limits(-limits.max_hitch_force_n, limits.max_hitch_force_n)
        pressure = Limits(limits.min_tire_pressure_pa, limits.max_tire_pressure_pa)

        def stream(name, values, timeout_s, rate_hz, history=True):
            return _Input(InputGuard(name, values, timeout_s, limits.backwards_s),
                          InputHealth(name, rate_hz, limits.rate_tolerance),
                          History() if history else None)

        self.inputs = {
            "imu": stream("imu", {"ax": acc, "ay": acc, "az": Limits(
                G_MPS2 - limits.max_acceleration_mps2, G_MPS2 + limits.max_acceleration_mps2)},
                limits.imu_timeout_s, limits.imu_rate_hz, history=False),
            "ground_speed": stream("ground_speed", {"speed": Limits(
                -limits.max_speed_mps, limits.max_speed_mps)}, limits.speed_timeout_s,
                limits.speed_rate_hz),
            "hitch_force": stream("hitch_force", {"fx": force, "fz": force},
                                  limits.hitch_timeout_s, limits.hitch_rate_hz),
        }
        self.nominal_pa = {g.name: g.inflation_pa for g in vehicle.gears if isinstance(g, Wheel)}
        self.tires = tuple(self.nominal_pa)
        self.tire_of_frame = {g.frame_id: g.name for g in vehicle.gears if isinstance(g, Wheel)}
        self.imu_mount, self.hitch_frame = vehicle.imu, vehicle.hitch_frame
        for name in self.tires:
            self.inputs[f"tire_pressure[{name}]"] = stream(
                f"tire_pressure[{name}]", {"p": pressure}, limits.tire_pressure_timeout_s,
                limits.tire_pressure_rate_hz)

    @property
    def health(self) -> dict:
        """InputHealth of every input by name (``imu``, ``ground_speed``, ``tire_pressure[x]``)."""
        return {name: stream.health for name, stream in self.inputs.items()}

    def _take(self, name: str, stamp_s: float, values: dict, value=None,
              problem: str | None = None) -> Rejected | None:
        """Check a sample (``problem``: a reason found before, e.g. a wrong frame) and keep it."""
        stream = self.inputs[name]
        reason = problem or stream.guard.check(stamp_s, values)
        if reason is not None:
            stream.health.reject(reason)
            return Rejected(name, reason, stream.guard.stamp_problem(stamp_s) is None)
        stream.health.accepted(stamp_s)
        if stream.history is not None:
            stream.history.add(stamp_s, value)
        return None

    def speed(self, stamp_s: float, forward_mps: float) -> Rejected | None:
        """Take a ground-speed sample (m/s); return why it was dropped, or None."""
        return self._take("ground_speed", stamp_s, {"speed": forward_mps}, abs(forward_mps))

    def hitch(self, stamp_s: float, force_x_n: float, force_z_n: float,
              frame_id: str | None = None) -> Rejected | None:
        """Take a hitch-force sample: the implement's force on the tractor (N, x fwd, z up).

        ``frame_id`` (when given) must be the vehicle's hitch frame, whose axes are the body's.
        """
        problem = None if frame_id in (None, self.hitch_frame) else (
            f"hitch_force: frame {frame_id!r} is not the vehicle's hitch frame "
            f"{self.hitch_frame!r}")
        return self._take("hitch_force", stamp_s, {"fx": force_x_n, "fz": force_z_n},
                          (-force_x_n, -force_z_n), problem)   # rearward pull, downward push

    def tire_pressure(self, stamp_s: float, frame_id: str, absolute_pa: float
                      ) -> Rejected | None:
        """Take a tire's absolute pressure (Pa) in its wheel's frame; inflation = it - ambient.

        A frame that is no wheel of the vehicle is refused with ``input`` "tire_pressure".
        """
        gear = self.tire_of_frame.get(frame_id)
        if gear is None:
            return Rejected("tire_pressure", f"tire_pressure: {frame_id!r} names no tire of the "
                                             f"vehicle ({', '.join(self.tire_of_frame)})")
        inflation = absolute_pa - self.limits.ambient_pressure_pa
        return self._take(f"tire_pressure[{gear}]", stamp_s, {"p": inflation}, inflation)

    def imu(self, stamp_s: float, ax: float, ay: float, az: float, rate=None,
            frame_id: str | None = None, angular_velocity=(0.0, 0.0, 0.0)):
        """Return the Readings for an IMU sample (m/s2, gravity included), or a Rejected.

        Parameters
        ----------
        stamp_s : float
            Stamp of the sample, s.
        ax, ay, az : float
            Specific force along the IMU box's axes (gravity included, REP 145), m/s2; turned
            into the body frame with the box's mounting (pipeline.frames).
        rate : RateLimiter, optional
            Only samples it lets through are turned into Readings (all are checked); a
            rejected sample with a usable stamp still takes its slot, so that the caller can
            say the sample due then was not assessed.

        frame_id : str, optional
            The sample's frame; when given it must be the vehicle's IMU frame.
        angular_velocity : sequence of float
            Angular velocity about the box's axes, rad/s (for the lever arm of the box).

        Returns
        -------
        (Readings, str) or Rejected or None
            The readings and why they are degraded ("" when every input is fresh); None for
            a sample that ``rate`` holds back.
        """
        mount = self.imu_mount
        problem = None
        if frame_id not in (None, mount.frame):
            problem = f"imu: frame {frame_id!r} is not the vehicle's IMU frame {mount.frame!r}"
        elif not all(map(math.isfinite, (ax, ay, az, *angular_velocity))):
            # judged on the box's own axes, before the rotation mixes them
            wx, wy, wz = angular_velocity
            problem = self.inputs["imu"].guard.value_problem(
                {"ax": ax, "ay": ay, "az": az, "wx": wx, "wy": wy, "wz": wz})
        ax, ay, az = body_specific_force(mount, (ax, ay, az), angular_velocity)
        rejected = self._take("imu", stamp_s, {"ax": ax, "ay": ay, "az": az}, None, problem)
        due = rate is None or (rejected is None or rejected.stamped) and rate.due(stamp_s)
        if rejected is not None:
            return rejected if due else None
        if not due:
            return None
        reasons = []
        speed = self._value_at("ground_speed", stamp_s, 0.0, "speed taken as 0", reasons)
        pull, push = self._value_at("hitch_force", stamp_s, (0.0, 0.0), "no hitch force",
                                    reasons)
        inflation = {name: self._value_at(f"tire_pressure[{name}]", stamp_s,
                                          self.nominal_pa[name], "nominal inflation", reasons)
                     for name in self.tires}
        readings = Readings(speed_mps=speed, accel_x_mps2=ax, accel_y_mps2=ay,
                            accel_z_mps2=az - G_MPS2, drawbar_force_n=pull,
                            drawbar_vertical_n=push, inflation_pa=inflation)
        return readings, "; ".join(reasons)

    def _value_at(self, name, stamp_s, nominal, fallback, reasons):
        """Return the input's value valid at ``stamp_s``, or ``nominal`` with a reason."""
        value, reason = self.value_at(name, stamp_s)
        if reason:
            reasons.append(f"{reason}: {fallback}")
            return nominal
        return value

    def value_at(self, name: str, stamp_s: float) -> tuple:
        """Return (value, "") of input ``name`` valid at ``stamp_s`` (s), or (None, why not).

        The value of the latest valid sample at or before the stamp, within its timeout:
        ground speed (m/s), hitch force (rearward pull, downward push, N), a tire's inflation.
        """
        stream = self.inputs[name]
        entry = stream.history.at(stamp_s)
        if entry is None:
            return None, f"{name}: no valid sample before this one"
        age = stamp_s - entry[0]
        if age > stream.guard.timeout_s:
            return None, (f"{name}: last valid sample is {age:.2f} s old "
                          f"(timeout {stream.guard.timeout_s:g} s)")
        return entry[1], ""

    def set_timeouts(self, limits: InputLimits) -> None:
        """Take the timeouts of ``limits`` (s), keeping every sample."""
        self.limits = limits
        for name, stream in self.inputs.items():
            stream.guard.timeout_s = {
                "imu": limits.imu_timeout_s, "ground_speed": limits.speed_timeout_s,
                "hitch_force": limits.hitch_timeout_s}.get(name, limits.tire_pressure_timeout_s)

    def reset(self) -> None:
        """Forget every sample (the clock was reset: a bag replayed from its start)."""
        for stream in self.inputs.values():
            stream.guard.reset()
            stream.health.reset()
            if stream.history is not None:
                stream.history.clear()


class RateLimiter:
    """Lets through at most ``rate_hz`` events per second of sample time (0: every event).

    Sample time, not wall time, so that a replay at any speed and the offline analysis see
    the same events; :meth:`reset` starts afresh after a clock reset.
    """

    def __init__(self, rate_hz: float):
        if not (rate_hz >= 0 and math.isfinite(rate_hz)):
            raise ValueError(f"rate_hz must be finite and >= 0, got {rate_hz!r}")
        self.period_s = 1.0 / rate_hz if rate_hz else 0.0
        self.next_s = -math.inf

    def due(self, stamp_s: float) -> bool:
        """Return True when the event at ``stamp_s`` (s) is let through."""
        if stamp_s < self.next_s:
            return False
        if stamp_s >= self.next_s + self.period_s:           # first event, or after a gap
            self.next_s = stamp_s + self.period_s
        else:                                                 # stay on the period grid
            self.next_s += self.period_s
        return True

    def reset(self) -> None:
        """Start afresh (the clock was reset)."""
        self.next_s = -math.inf
