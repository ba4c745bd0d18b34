"""A tractor driven over a field in the tests.

Real GNSS messages (rosbags types), the physics core's patches and profiles, handed to a
FieldMapper as the chain hands them.
"""
from __future__ import annotations

import math
from functools import cache

import numpy as np

from soilcomp_ros.bag.common import build_typestore
from soilcomp_ros.physics.loads import Readings
from soilcomp_ros.pipeline.chain import Estimate, StressEstimate
from soilcomp_ros.pipeline.params import build_model, defaults

T0 = 1_750_000_000.0
LAT0, LON0 = 52.0, 10.0               # UTM zone 32N
M_PER_DEG_LAT = 111_250.0             # about, at 52 deg: only used to make the path


@cache
def types():
    return build_typestore().types


@cache
def model(soil: str = "soils/seed000_black_soil.yaml"):
    return build_model({**defaults("comparator"), "soil_config": soil})


def header(t: float):
    tp = types()
    sec = math.floor(t)
    return tp["std_msgs/msg/Header"](stamp=tp["builtin_interfaces/msg/Time"](
        sec=sec, nanosec=min(round((t - sec) * 1e9), 999_999_999)), frame_id="gnss_link")


def fix(t: float, lat: float, lon: float, status: int = 0):
    tp = types()
    return tp["sensor_msgs/msg/NavSatFix"](
        header=header(t), status=tp["sensor_msgs/msg/NavSatStatus"](status=status, service=1),
        latitude=lat, longitude=lon, altitude=100.0, position_covariance=np.zeros(9),
        position_covariance_type=0)


def heading(t: float, enu_yaw: float):
    tp = types()
    q = tp["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(enu_yaw / 2),
                                           w=math.cos(enu_yaw / 2))
    return tp["geometry_msgs/msg/QuaternionStamped"](header=header(t), quaternion=q)


@cache
def sample(load_factor: float = 1.0):
    """(patches, profiles) of the tractor working, its gear loads times ``load_factor``."""
    m = model()
    readings = Readings(speed_mps=2.0, accel_x_mps2=0.0, accel_y_mps2=0.0, accel_z_mps2=0.0,
                        drawbar_force_n=25e3, drawbar_vertical_n=5e3,
                        inflation_pa={g.name: g.inflation_pa for g in m.vehicle.gears})
    loads = m.loads(readings)
    patches = m.patches(loads.total_n * load_factor, loads.lateral_shift_m,
                        loads.longitudinal_shift_m, readings.inflation_pa)
    profiles = m.profiles(patches)
    return loads, patches, [*profiles.per_gear, profiles.vehicle]


def latlon(east_m: float, north_m: float) -> tuple[float, float]:
    """Return the position east and north of (LAT0, LON0), m (a local approximation)."""
    return (LAT0 + north_m / M_PER_DEG_LAT,
            LON0 + east_m / (M_PER_DEG_LAT * math.cos(math.radians(LAT0))))


def drive(mapper, start_s: float, east_m: float, north_m: float, yaw: float, length_m: float,
          speed_mps: float = 2.0, load_factor: float = 1.0, outage=None, order="fix first",
          lag: int = 0):
    """Drive straight from (east, north) along ENU ``yaw`` for ``length_m`` at 10 Hz.

    ``outage``: (from, to) in s after ``start_s`` without fixes. ``order``: "fix first" hands
    each fix and heading before the sample, "sample first" after it, "profiles first" also
    the sample's stress profiles before its patches (two nodes send them); ``lag``: each sample
    comes that many fixes after its own (as behind a busy graph). Returns the end time.
    """
    loads, patches, profiles = sample(load_factor)
    steps = round(length_m / speed_mps * 10)
    late = []
    for k in range(steps + 1):
        t = start_s + k / 10
        d = speed_mps * k / 10
        lat, lon = latlon(east_m + d * math.cos(yaw), north_m + d * math.sin(yaw))
        gnss = [] if outage and outage[0] <= k / 10 < outage[1] else [fix(t, lat, lon)]
        gnss.append(heading(t, yaw))
        pair = [Estimate(t, loads, patches, {}), StressEstimate(t, profiles)]
        late.append(pair[::-1] if order == "profiles first" else pair)
        chain = late.pop(0) if len(late) > lag else []
        if k == steps:
            chain += [item for items in late for item in items]
        for item in (gnss + chain if order == "fix first" else chain + gnss):
            if isinstance(item, Estimate):
                mapper.patches(item)
            elif isinstance(item, StressEstimate):
                mapper.stress(item)
            elif hasattr(item, "latitude"):
                mapper.fix(item)
            else:
                mapper.heading(item)
    return start_s + steps / 10


def cell_offsets(field_map, cells, enu_yaw: float, east_m: float = 0.0, north_m: float = 0.0):
    """Return (along, across) of the cells' centres from a path (m).

    The path starts at the point (east, north) of :func:`latlon` and runs along ENU
    ``enu_yaw``; across is positive to its left.
    """
    e0, n0 = field_map.projection.to_metres(*latlon(east_m, north_m))
    yaw = field_map.projection.grid_yaw(enu_yaw)
    de = (cells.column + 0.5) * field_map.cell_m - e0
    dn = (cells.row + 0.5) * field_map.cell_m - n0
    return (de * math.cos(yaw) + dn * math.sin(yaw), -de * math.sin(yaw) + dn * math.cos(yaw))
