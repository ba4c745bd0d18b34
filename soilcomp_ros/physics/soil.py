"""Soil description, presets from the papers and precompression-stress (soil strength) profiles.

`Soil` fields (all plain floats, SI units; ``None`` where the source gives no value):

========================  ==============  ==========================================================
field                     unit            meaning
========================  ==============  ==========================================================
name                      --              label
kc                        N/m^(n+1)       Bekker cohesive modulus (seed 004 eq. 3)
kphi                      N/m^(n+2)       Bekker frictional modulus (seed 004 eq. 3)
n                         --              Bekker sinkage exponent
cohesion_pa               Pa              Mohr-Coulomb cohesion c (seed 004 eq. 1, seed 002 eq. 9)
friction_angle_rad        rad             angle of internal friction phi
shear_modulus_k_m         m               shear deformation modulus K (seed 002 eq. 12)
concentration_factor      --              Frohlich concentration factor v (seed 000 eq. 21)
bulk_density_kg_m3        kg/m^3          dry bulk density (pedotransfer input, seed 001 eq. 29)
clay_fraction             -- (0-1)        clay mass fraction (pedotransfer input)
matric_suction_pa         Pa              matric suction (pedotransfer input)
compression_index         --              lambda of the virgin compression line (soil_memory)
precompression            StrengthProfile precompression stress Pc per depth
shear_limit_m             m               tangential displacement at tau_max (seed 004, x_lim)
water_retention           WaterRetention  water content against matric suction (van Genuchten)
========================  ==============  ==========================================================

`StrengthProfile` holds ``depths_m`` (m, strictly increasing, >= 0) and ``pc_pa`` (Pa, > 0) as
tuples; `StrengthProfile.at` interpolates linearly and holds the end values beyond the ends.

Seed 004 describes loading/unloading soil stiffness (its Fig. 7, K_I and K_II) but prints no
values, so `Soil` has no field for them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Severiano et al. (2013) Pc = a h^b (h in kPa, Pc in kPa): (upper clay fraction, a, b).
SEVERIANO_2013_CLASSES: tuple[tuple[float, float, float], ...] = (
    (0.20, 129.0, 0.15),
    (0.31, 123.3, 0.13),
    (0.37, 85.0, 0.17),
    (0.52, 70.1, 0.16),
    (math.inf, 62.7, 0.15),
)

PARTICLE_DENSITY_KG_M3 = 2650.0


def _as_finite(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return array


def _check_fraction(name: str, value: np.ndarray) -> None:
    if np.any((value < 0.0) | (value > 1.0)):
        raise ValueError(f"{name} must be a fraction in [0, 1], got {value!r}")


def _check_positive(name: str, value: np.ndarray) -> None:
    if np.any(value <= 0.0):
        raise ValueError(f"{name} must be > 0, got {value!r}")


def pc_schjonning_lamande_2018(bulk_density_kg_m3, clay_fraction, matric_suction_pa) -> np.ndarray:
    """Precompression stress from bulk density, clay and suction (Schjonning & Lamande 2018).

    Pc = (-26.51 + 25.57 BD - 20.40 clay + 10.26 clay pF)^2 kPa, with BD in g/cm^3 and
    pF = log10(suction in hPa); converted here from and to SI.

    Parameters
    ----------
    bulk_density_kg_m3 : array_like
        Dry bulk density (kg/m^3), 0 < BD < 2650.
    clay_fraction : array_like
        Clay mass fraction (0-1).
    matric_suction_pa : array_like
        Matric suction (Pa), > 0.

    Returns
    -------
    numpy.ndarray
        Precompression stress Pc (Pa), broadcast shape of the inputs.

    Raises
    ------
    ValueError
        On non-finite or out-of-range inputs, or where the bracket is negative (outside the
        model's range, where squaring would return a meaningless positive value).
    """
    bd = _as_finite("bulk_density_kg_m3", bulk_density_kg_m3)
    clay = _as_finite("clay_fraction", clay_fraction)
    suction = _as_finite("matric_suction_pa", matric_suction_pa)
    if np.any((bd <= 0.0) | (bd >= PARTICLE_DENSITY_KG_M3)):
        raise ValueError(f"bulk_density_kg_m3 must be in (0, 2650), got {bulk_density_kg_m3!r}")
    _check_fraction("clay_fraction", clay)
    _check_positive("matric_suction_pa", suction)
    pf = np.log10(suction / 100.0)
    bracket = -26.51 + 25.57 * bd / 1000.0 - 20.40 * clay + 10.26 * clay * pf
    if np.any(bracket < 0.0):
        raise ValueError(
            "Schjonning & Lamande (2018) bracket is negative (inputs outside the model's range): "
            f"bulk_density_kg_m3={bulk_density_kg_m3!r}, clay_fraction={clay_fraction!r}, "
            f"matric_suction_pa={matric_suction_pa!r}"
        )
    return bracket**2 * 1000.0


def pc_severiano_2013(clay_fraction, matric_suction_pa) -> np.ndarray:
    """Precompression stress from suction by clay class (Severiano et al. 2013).

    Pc = a h^b kPa with h the suction in kPa and (a, b) from `SEVERIANO_2013_CLASSES`:
    clay <= 20 %: (129, 0.15); 20-31 %: (123.3, 0.13); 31-37 %: (85, 0.17);
    37-52 %: (70.1, 0.16); > 52 %: (62.7, 0.15). A class includes its upper bound.

    Parameters
    ----------
    clay_fraction : array_like
        Clay mass fraction (0-1).
    matric_suction_pa : array_like
        Matric suction (Pa), > 0.

    Returns
    -------
    numpy.ndarray
        Precompression stress Pc (Pa), broadcast shape of the inputs.
    """
    clay = _as_finite("clay_fraction", clay_fraction)
    suction = _as_finite("matric_suction_pa", matric_suction_pa)
    _check_fraction("clay_fraction", clay)
    _check_positive("matric_suction_pa", suction)
    upper, a, b = (np.array(column) for column in zip(*SEVERIANO_2013_CLASSES, strict=True))
    index = np.searchsorted(upper, clay, side="left")
    return a[index] * (suction / 1000.0) ** b[index] * 1000.0


PEDOTRANSFER_MODELS = ("schjonning_lamande_2018", "severiano_2013")

WILTING_POINT_SUCTION_PA = 1.5e6
"""Matric suction at the permanent wilting point, pF 4.2 (Pa): field soil dries no further."""


def suction_for_pc(pc_pa, clay_fraction, bulk_density_kg_m3=None,
                   model: str = "schjonning_lamande_2018") -> np.ndarray:
    """Matric suction at which a pedotransfer function gives Pc: the inverse of the model.

    * ``"severiano_2013"``: Pc = a h^b, so h = (Pc / a)^(1 / b) (kPa, class of the clay).
    * ``"schjonning_lamande_2018"``: sqrt(Pc) = -26.51 + 25.57 BD - 20.40 clay + 10.26 clay pF,
      so pF = (sqrt(Pc) + 26.51 - 25.57 BD + 20.40 clay) / (10.26 clay) and h = 10^pF hPa.

    Parameters
    ----------
    pc_pa : array_like
        Precompression stress (Pa), > 0.
    clay_fraction : array_like
        Clay mass fraction (0-1); > 0 for "schjonning_lamande_2018", whose Pc does not
        depend on suction without clay.
    bulk_density_kg_m3 : array_like, optional
        Dry bulk density (kg/m^3); needed by "schjonning_lamande_2018".
    model : str
        One of `PEDOTRANSFER_MODELS`.

    Returns
    -------
    numpy.ndarray
        Matric suction (Pa), broadcast shape of the inputs.
    """
    pc = _as_finite("pc_pa", pc_pa)
    clay = _as_finite("clay_fraction", clay_fraction)
    _check_positive("pc_pa", pc)
    _check_fraction("clay_fraction", clay)
    if model == "severiano_2013":
        upper, a, b = (np.array(column) for column in zip(*SEVERIANO_2013_CLASSES, strict=True))
        index = np.searchsorted(upper, clay, side="left")
        return (pc / 1000.0 / a[index]) ** (1.0 / b[index]) * 1000.0
    if model != "schjonning_lamande_2018":
        raise ValueError(f"model must be one of {PEDOTRANSFER_MODELS}, got {model!r}")
    if bulk_density_kg_m3 is None:
        raise ValueError("bulk_density_kg_m3 is required by schjonning_lamande_2018")
    bd = _as_finite("bulk_density_kg_m3", bulk_density_kg_m3) / 1000.0
    if np.any(clay <= 0.0):
        raise ValueError("schjonning_lamande_2018: without clay Pc does not depend on suction")
    pf = (np.sqrt(pc / 1000.0) + 26.51 - 25.57 * bd + 20.40 * clay) / (10.26 * clay)
    return 10.0**pf * 100.0


@dataclass(frozen=True)
class StrengthProfile:
    """Precompression stress Pc per depth, linearly interpolated.

    Parameters
    ----------
    depths_m : tuple of float
        Depths (m, >= 0, strictly increasing); lists are accepted and stored as tuples.
    pc_pa : tuple of float
        Precompression stress at those depths (Pa, > 0).
    source : str
        Where the values come from ("configured" or a pedotransfer model name).
    """

    depths_m: tuple[float, ...]
    pc_pa: tuple[float, ...]
    source: str = "configured"

    def __post_init__(self) -> None:
        depths = _as_finite("depths_m", self.depths_m).ravel()
        pc = _as_finite("pc_pa", self.pc_pa).ravel()
        if depths.size == 0 or depths.size != pc.size:
            raise ValueError(
                f"depths_m and pc_pa must be non-empty and of equal length, got "
                f"{self.depths_m!r} and {self.pc_pa!r}"
            )
        if np.any(depths < 0.0) or np.any(np.diff(depths) <= 0.0):
            raise ValueError(
                f"depths_m must be >= 0 and strictly increasing, got {self.depths_m!r}"
            )
        _check_positive("pc_pa", pc)
        object.__setattr__(self, "depths_m", tuple(depths.tolist()))
        object.__setattr__(self, "pc_pa", tuple(pc.tolist()))

    @classmethod
    def uniform(cls, pc_pa: float) -> StrengthProfile:
        """Return the same Pc (Pa) at every depth."""
        return cls((0.0,), (pc_pa,))

    @classmethod
    def from_pedotransfer(
        cls,
        depths_m,
        clay_fraction,
        matric_suction_pa,
        bulk_density_kg_m3=None,
        model: str = "schjonning_lamande_2018",
    ) -> StrengthProfile:
        """Compute Pc per depth with a pedotransfer function.

        Parameters
        ----------
        depths_m : array_like
            Depths (m), strictly increasing.
        clay_fraction : array_like
            Clay mass fraction per depth or one value.
        matric_suction_pa : array_like
            Matric suction per depth or one value (Pa).
        bulk_density_kg_m3 : array_like, optional
            Bulk density per depth or one value (kg/m^3); needed by "schjonning_lamande_2018".
        model : str
            "schjonning_lamande_2018" (default) or "severiano_2013".

        Returns
        -------
        StrengthProfile
            Profile with ``source`` set to the model name.
        """
        depths = _as_finite("depths_m", depths_m)
        if model == "schjonning_lamande_2018":
            if bulk_density_kg_m3 is None:
                raise ValueError("bulk_density_kg_m3 is required by schjonning_lamande_2018")
            pc = pc_schjonning_lamande_2018(bulk_density_kg_m3, clay_fraction, matric_suction_pa)
        elif model == "severiano_2013":
            pc = pc_severiano_2013(clay_fraction, matric_suction_pa)
        else:
            raise ValueError(f"model must be one of {PEDOTRANSFER_MODELS}, got {model!r}")
        pc = np.broadcast_to(pc, depths.shape)
        return cls(tuple(depths.tolist()), tuple(pc.tolist()), source=model)

    def at(self, depth_m) -> np.ndarray:
        """Return Pc (Pa) at depth(s) ``depth_m`` (m); end values hold beyond the profile."""
        depth = _as_finite("depth_m", depth_m)
        if np.any(depth < 0.0):
            raise ValueError(f"depth_m must be >= 0, got {depth_m!r}")
        return np.interp(depth, self.depths_m, self.pc_pa)


@dataclass(frozen=True)
class WaterRetention:
    """Water retention curve of van Genuchten (1980): volumetric water content against suction.

    ``theta(h) = theta_r + (theta_s - theta_r) / (1 + (h / h_a)^n)^m`` with ``m = 1 - 1/n`` and
    ``h_a = 1 / alpha`` written as a suction (Pa); inverted,
    ``h = h_a (Se^(-1/m) - 1)^(1/n)`` with ``Se = (theta - theta_r) / (theta_s - theta_r)``.
    Carsel and Parrish (1988) give class averages, e.g. sandy loam theta_r 0.065,
    theta_s 0.41, alpha 7.5 1/m (h_a 1.31 kPa), n 1.89.

    Parameters
    ----------
    residual_water_content, saturated_water_content : float
        theta_r and theta_s (m^3/m^3), 0 <= theta_r < theta_s <= 1.
    air_entry_pa : float
        h_a = 1 / alpha as a suction (Pa), > 0.
    n : float
        Shape exponent, > 1.
    """

    residual_water_content: float
    saturated_water_content: float
    air_entry_pa: float
    n: float

    def __post_init__(self) -> None:
        theta_r, theta_s = self.residual_water_content, self.saturated_water_content
        if not (math.isfinite(theta_r) and math.isfinite(theta_s)
                and 0.0 <= theta_r < theta_s <= 1.0):
            raise ValueError(f"residual_water_content and saturated_water_content must be "
                             f"0 <= theta_r < theta_s <= 1, got {theta_r!r}, {theta_s!r}")
        _check_range("air_entry_pa", self.air_entry_pa, 0.0, math.inf)
        _check_range("n", self.n, 1.0, math.inf)

    def suction_pa(self, water_content) -> np.ndarray:
        """Return the matric suction (Pa) at volumetric water content(s) (m^3/m^3).

        Raises
        ------
        ValueError
            For a water content at or below theta_r (no finite suction) or above theta_s.
        """
        theta = _as_finite("water_content", water_content)
        theta_r, theta_s = self.residual_water_content, self.saturated_water_content
        if np.any((theta <= theta_r) | (theta > theta_s)):
            raise ValueError(f"water_content must be in ({theta_r}, {theta_s}] (van Genuchten: "
                             f"residual to saturated), got {water_content!r}")
        m = 1.0 - 1.0 / self.n
        saturation = (theta - theta_r) / (theta_s - theta_r)
        return self.air_entry_pa * (saturation ** (-1.0 / m) - 1.0) ** (1.0 / self.n)

    def water_content(self, suction_pa) -> np.ndarray:
        """Return the volumetric water content (m^3/m^3) at matric suction(s) (Pa, >= 0)."""
        h = _as_finite("suction_pa", suction_pa)
        if np.any(h < 0.0):
            raise ValueError(f"suction_pa must be >= 0, got {suction_pa!r}")
        m = 1.0 - 1.0 / self.n
        theta_r, theta_s = self.residual_water_content, self.saturated_water_content
        return theta_r + (theta_s - theta_r) / (1.0 + (h / self.air_entry_pa) ** self.n) ** m


def _check_range(name: str, value: float | None, low: float, high: float, closed: str = "()"):
    """Raise unless ``value`` is None or finite and within the interval; closed is "()", "[)"..."""
    if value is None:
        return
    above = value >= low if closed[0] == "[" else value > low
    below = value <= high if closed[1] == "]" else value < high
    if not (math.isfinite(value) and above and below):
        raise ValueError(f"{name} must be in {closed[0]}{low}, {high}{closed[1]}, got {value!r}")


@dataclass(frozen=True)
class Soil:
    """Soil parameters; see the module docstring for the fields and their units."""

    name: str
    kc: float
    kphi: float
    n: float
    cohesion_pa: float
    friction_angle_rad: float
    shear_modulus_k_m: float | None = None
    concentration_factor: float | None = None
    bulk_density_kg_m3: float | None = None
    clay_fraction: float | None = None
    matric_suction_pa: float | None = None
    precompression: StrengthProfile | None = None
    shear_limit_m: float | None = None
    water_retention: WaterRetention | None = None
    compression_index: float | None = None

    def __post_init__(self) -> None:
        if not math.isfinite(self.kc):
            raise ValueError(f"kc must be finite, got {self.kc!r}")
        _check_range("kphi", self.kphi, 0.0, math.inf)
        _check_range("n", self.n, 0.0, math.inf)
        _check_range("cohesion_pa", self.cohesion_pa, 0.0, math.inf, "[)")
        _check_range("friction_angle_rad", self.friction_angle_rad, 0.0, math.pi / 2, "[)")
        _check_range("shear_modulus_k_m", self.shear_modulus_k_m, 0.0, math.inf)
        _check_range("concentration_factor", self.concentration_factor, 1.0, math.inf, "[)")
        _check_range("bulk_density_kg_m3", self.bulk_density_kg_m3, 0.0, PARTICLE_DENSITY_KG_M3)
        _check_range("clay_fraction", self.clay_fraction, 0.0, 1.0, "[]")
        _check_range("matric_suction_pa", self.matric_suction_pa, 0.0, math.inf)
        _check_range("shear_limit_m", self.shear_limit_m, 0.0, math.inf)
        _check_range("compression_index", self.compression_index, 0.0, math.inf)

    def strength_profile(self, model: str = "schjonning_lamande_2018") -> StrengthProfile:
        """Return the configured Pc profile, else a depth-uniform one from the pedotransfer inputs.

        Parameters
        ----------
        model : str
            Pedotransfer model used when no profile is configured (see
            `StrengthProfile.from_pedotransfer`).

        Raises
        ------
        ValueError
            If neither a profile nor the pedotransfer inputs the model needs are given.
        """
        if self.precompression is not None:
            return self.precompression
        if self.clay_fraction is None or self.matric_suction_pa is None:
            raise ValueError(
                f"soil {self.name!r} has no precompression profile and no clay_fraction and "
                "matric_suction_pa for a pedotransfer function"
            )
        return StrengthProfile.from_pedotransfer(
            (0.0,), self.clay_fraction, self.matric_suction_pa, self.bulk_density_kg_m3, model
        )

    @property
    def pedotransfer_model(self) -> str | None:
        """Pedotransfer function that gives this soil's Pc from suction; None for a Pc table."""
        if self.precompression is not None:
            source = self.precompression.source
            return source if source in PEDOTRANSFER_MODELS else None
        if self.clay_fraction is None or self.matric_suction_pa is None:
            return None
        return "schjonning_lamande_2018"             # strength_profile's default

    def strength_at_suction(self, matric_suction_pa, depths_m=None) -> StrengthProfile:
        """Return the Pc profile at another matric suction (a wetter or drier soil).

        Parameters
        ----------
        matric_suction_pa : array_like
            Matric suction (Pa), one value or one per depth.
        depths_m : array_like, optional
            Depths of the profile (m); default those of the soil's own profile.

        Raises
        ------
        ValueError
            If the soil's Pc is not a pedotransfer function of suction (a table), or the
            function refuses the suction.
        """
        model = self.pedotransfer_model
        if model is None:
            raise ValueError(f"the Pc of soil {self.name!r} is not a pedotransfer function of "
                             "matric suction")
        if depths_m is None:
            depths_m = self.strength_profile().depths_m
        return StrengthProfile.from_pedotransfer(depths_m, self.clay_fraction,
                                                 matric_suction_pa, self.bulk_density_kg_m3,
                                                 model)

    def suction_for_pc(self, pc_pa) -> np.ndarray:
        """Return the matric suction (Pa) at which this soil's Pc would be ``pc_pa`` (Pa).

        Raises
        ------
        ValueError
            If the soil's Pc is not a pedotransfer function of suction.
        """
        model = self.pedotransfer_model
        if model is None:
            raise ValueError(f"the Pc of soil {self.name!r} is not a pedotransfer function of "
                             "matric suction")
        return suction_for_pc(pc_pa, self.clay_fraction, self.bulk_density_kg_m3, model)


#: Seed 000 Table 1: black-soil sandy loam of the field test (Jianshan Farm).
BLACK_SOIL_SANDY_LOAM = Soil(
    name="black_soil_sandy_loam",
    kc=24.9e3,
    kphi=3.573e6,
    n=1.09,
    cohesion_pa=2.5e3,
    friction_angle_rad=math.radians(28.2),
    shear_modulus_k_m=0.041,
    concentration_factor=2.0,
)

#: Seed 004 Table 4 (kN/m^(n+1), kN/m^(n+2), kPa and degrees converted); x_lim = 5 mm (sec. 4).
NORTH_GOWER_LOAM = Soil(
    name="north_gower_loam",
    kc=41.6e3,
    kphi=2471e3,
    n=0.73,
    cohesion_pa=6.1e3,
    friction_angle_rad=math.radians(26.6),
    shear_limit_m=0.005,
)

#: Seed 004 Table 4, the softer of its two soils.
UPLAND_SANDY_LOAM = Soil(
    name="upland_sandy_loam",
    kc=65.5e3,
    kphi=1418e3,
    n=0.97,
    cohesion_pa=3.3e3,
    friction_angle_rad=math.radians(33.7),
    shear_limit_m=0.005,
)

SOIL_PRESETS: dict[str, Soil] = {
    soil.name: soil for soil in (BLACK_SOIL_SANDY_LOAM, NORTH_GOWER_LOAM, UPLAND_SANDY_LOAM)
}


def soil_preset(name: str) -> Soil:
    """Return the preset soil called ``name`` (a key of `SOIL_PRESETS`)."""
    try:
        return SOIL_PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown soil preset {name!r}; known: {sorted(SOIL_PRESETS)}") from None
