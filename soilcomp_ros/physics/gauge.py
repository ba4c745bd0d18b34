"""Vibrating-wire earth-pressure gauge conversion (seed 000 eq. 22).

P = K (f_i^2 - f_0^2) + K_t (T_i - T_0), with P the compressive stress, f_i the wire frequency,
f_0 the reference frequency, T_i the temperature and T_0 the calibration temperature. The paper
states P and K in MPa and MPa/Hz^2; `GaugeCalibration` holds SI (Pa, Pa/Hz^2, Pa/degC) and
`GaugeCalibration.from_datasheet` converts from the paper's units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MPA = 1e6


@dataclass(frozen=True)
class GaugeCalibration:
    """Calibration constants of one vibrating-wire gauge (seed 000 eq. 22).

    Parameters
    ----------
    gauge_id : str
        Identifier (e.g. channel name of the VTN-416 collector).
    k_pa_per_hz2 : float
        Linear coefficient K between f^2 and stress (Pa/Hz^2), > 0 (frequency rises with load).
    f0_hz : float
        Reference frequency in the initial state (Hz), > 0.
    kt_pa_per_degc : float
        Temperature coefficient K_t (Pa/degC), any sign.
    t0_degc : float
        Temperature at calibration (degC).
    depth_m : float
        Burial depth (m), >= 0 (seed 000: 0.10, 0.20, 0.30 m).
    lateral_m : float
        Lateral offset from the tire centreline (m, + left).
    """

    gauge_id: str
    k_pa_per_hz2: float
    f0_hz: float
    kt_pa_per_degc: float = 0.0
    t0_degc: float = 20.0
    depth_m: float = 0.0
    lateral_m: float = 0.0

    def __post_init__(self) -> None:
        values = {
            "k_pa_per_hz2": self.k_pa_per_hz2,
            "f0_hz": self.f0_hz,
            "kt_pa_per_degc": self.kt_pa_per_degc,
            "t0_degc": self.t0_degc,
            "depth_m": self.depth_m,
            "lateral_m": self.lateral_m,
        }
        for key, value in values.items():
            if not math.isfinite(value):
                raise ValueError(f"gauge {self.gauge_id!r}: {key} must be finite, got {value!r}")
        for key in ("k_pa_per_hz2", "f0_hz"):
            if values[key] <= 0.0:
                raise ValueError(f"gauge {self.gauge_id!r}: {key} must be > 0, got {values[key]!r}")
        if self.depth_m < 0.0:
            raise ValueError(f"gauge {self.gauge_id!r}: depth_m must be >= 0, got {self.depth_m!r}")

    @classmethod
    def from_datasheet(
        cls,
        gauge_id: str,
        k_mpa_per_hz2: float,
        f0_hz: float,
        kt_mpa_per_degc: float = 0.0,
        t0_degc: float = 20.0,
        depth_m: float = 0.0,
        lateral_m: float = 0.0,
    ) -> GaugeCalibration:
        """Build from the paper's units: K in MPa/Hz^2, K_t in MPa/degC (seed 000 eq. 22)."""
        return cls(
            gauge_id, k_mpa_per_hz2 * MPA, f0_hz, kt_mpa_per_degc * MPA, t0_degc, depth_m, lateral_m
        )


def _finite(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return array


def _temperature_term(cal: GaugeCalibration, temperature_degc) -> np.ndarray:
    if temperature_degc is None:
        return np.asarray(0.0)
    return cal.kt_pa_per_degc * (_finite("temperature_degc", temperature_degc) - cal.t0_degc)


def gauge_stress(cal: GaugeCalibration, frequency_hz, temperature_degc=None) -> np.ndarray:
    """Convert wire frequency to compressive stress (seed 000 eq. 22).

    Parameters
    ----------
    cal : GaugeCalibration
        Gauge constants.
    frequency_hz : array_like
        Wire frequency f_i (Hz), > 0.
    temperature_degc : array_like, optional
        Gauge temperature T_i (degC); None means T_i = T_0 (no correction).

    Returns
    -------
    numpy.ndarray
        Compressive stress P (Pa), broadcast shape of the inputs.
    """
    f = _finite("frequency_hz", frequency_hz)
    if np.any(f <= 0.0):
        raise ValueError(f"frequency_hz must be > 0, got {frequency_hz!r}")
    return cal.k_pa_per_hz2 * (f**2 - cal.f0_hz**2) + _temperature_term(cal, temperature_degc)


def gauge_frequency(cal: GaugeCalibration, stress_pa, temperature_degc=None) -> np.ndarray:
    """Invert seed 000 eq. 22: the wire frequency (Hz) that reads ``stress_pa`` (Pa).

    f = sqrt(f_0^2 + (P - K_t (T - T_0)) / K).

    Parameters
    ----------
    cal : GaugeCalibration
        Gauge constants.
    stress_pa : array_like
        Compressive stress P (Pa).
    temperature_degc : array_like, optional
        Gauge temperature T_i (degC); None means T_i = T_0.

    Returns
    -------
    numpy.ndarray
        Frequency f_i (Hz), broadcast shape of the inputs.

    Raises
    ------
    ValueError
        On NaN/inf, or if the stress is below what any positive frequency can read.
    """
    stress = _finite("stress_pa", stress_pa)
    load_pa = stress - _temperature_term(cal, temperature_degc)
    f_squared = cal.f0_hz**2 + load_pa / cal.k_pa_per_hz2
    if np.any(f_squared <= 0.0):
        raise ValueError(
            f"gauge {cal.gauge_id!r}: stress_pa={stress_pa!r} is below the reading at f -> 0"
        )
    return np.sqrt(f_squared)


@dataclass(frozen=True)
class GaugeSite:
    """One buried gauge of a field set-up: its calibration, collector channel and position.

    Parameters
    ----------
    calibration : GaugeCalibration
        Constants of seed 000 eq. 22 plus depth_m and lateral_m (m, + left of the centreline
        of the tire or track that passes over the gauge).
    channel : int
        Collector channel that reads the gauge, from 1.
    line : str
        Name of the measuring line across the tire (e.g. ``"inner"``, ``"mid"``, ``"outer"``).
    along_track_m : float
        Position along the test track, m from the start of the run.
    """

    calibration: GaugeCalibration
    channel: int
    line: str
    along_track_m: float


@dataclass(frozen=True)
class GaugeLayout:
    """The gauges of one field set-up (``config/fields/*.yaml``, :func:`load_gauge_layout`).

    Parameters
    ----------
    name : str
        Set-up name.
    gear : str
        Running gear (vehicle description name) whose tire passes over the gauges.
    sites : tuple of GaugeSite
        The gauges, channels unique.
    """

    name: str
    gear: str
    sites: tuple[GaugeSite, ...]


_YAML_KEYS = {"k_pa_per_hz2": "k_mpa_per_hz2", "kt_pa_per_degc": "kt_mpa_per_degc"}


GAUGE_CONSTANT_RANGES = {"k_mpa_per_hz2": (None, 1e-3), "f0_hz": (None, 20e3),
                         "kt_mpa_per_degc": (-1.0, 1.0), "t0_degc": (-60.0, 100.0)}
"""Physical ranges (inclusive) of the eq. 22 constants in a field set-up; the calibration
checks their signs. A vibrating-wire gauge sings at 400-6000 Hz with K near 3e-7 MPa/Hz^2."""


def load_gauge_layout(path) -> GaugeLayout:
    """Read a field set-up of vibrating-wire gauges (layout and seed 000 eq. 22 constants).

    The YAML holds ``name``, ``gear``, ``along_track`` (length), ``lines`` (line name ->
    lateral offset, length, + left of the tire centreline) and ``gauges``: a list of ``id``,
    ``channel`` (1-32), ``line``, ``depth`` (length) and the eq. 22 constants in the paper's
    units, ``k_mpa_per_hz2``, ``f0_hz``, ``kt_mpa_per_degc``, ``t0_degc``. Lengths carry units
    ("10 cm").

    Parameters
    ----------
    path : str or PathLike
        The YAML file.

    Returns
    -------
    GaugeLayout
        Gauges in file order, SI units.

    Raises
    ------
    ConfigError
        Unknown or missing key, wrong unit, impossible value, duplicate id or channel,
        unknown line; the message names the file and the key path (e.g. ``gauges[2].line``).
    """
    from soilcomp_ros.physics.config import (
        MAX_ALONG_TRACK_M,
        MAX_DEPTH_M,
        MAX_HALF_WIDTH_M,
        _read_yaml,
        _Section,
    )

    top = _read_yaml(path)
    name, gear = top.text("name"), top.text("gear")
    along_track = top.quantity("along_track", "length", low=-MAX_ALONG_TRACK_M,
                               high=MAX_ALONG_TRACK_M)
    lines_section = top.section("lines")
    lines = {str(key): lines_section.quantity(key, "length", low=-MAX_HALF_WIDTH_M,
                                              high=MAX_HALF_WIDTH_M)
             for key in lines_section.data}
    sites, seen = [], {"id": set(), "channel": set()}
    for index, entry in enumerate(top.sequence("gauges")):
        gauge = _Section(path, entry, f"gauges[{index}]")
        gauge_id = gauge.text("id")
        channel = gauge.raw("channel")
        if isinstance(channel, bool) or not isinstance(channel, int) or not 1 <= channel <= 32:
            raise gauge.error("channel", f"expected an integer 1..32, got {channel!r}")
        line = gauge.text("line", tuple(lines))
        depth = gauge.quantity("depth", "length", low=0.0, high=MAX_DEPTH_M)
        constants = [gauge.number(key, low=low, high=high) for key, (low, high) in
                     GAUGE_CONSTANT_RANGES.items()]
        gauge.done()
        for key, value in (("id", gauge_id), ("channel", channel)):
            if value in seen[key]:
                raise gauge.error(key, f"duplicate {key} {value!r}")
            seen[key].add(value)
        try:
            calibration = GaugeCalibration.from_datasheet(
                gauge_id, *constants, depth_m=depth, lateral_m=lines[line])
        except ValueError as exc:  # "gauge 'id': <field> must be ..." -> the YAML key
            field = str(exc).split(": ", 1)[-1].split(" ")[0]
            raise gauge.error(_YAML_KEYS.get(field, field), str(exc)) from None
        sites.append(GaugeSite(calibration, channel, line, along_track))
    top.done()
    return GaugeLayout(name, gear, tuple(sites))
