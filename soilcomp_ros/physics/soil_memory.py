"""The soil's memory of the passes over it: precompression raised, bulk density increased.

A pass loads the soil at a depth with the vertical stress sigma_z. Where sigma_z stays below
the precompression stress Pc the soil recompresses elastically and recovers: nothing is
remembered. Where it exceeds Pc the soil is compressed along its virgin compression line and
is afterwards precompressed to the stress it reached (compaction-models notes, "Deformation";
O'Sullivan and Robertson 1996 as in SoilFlex):

    Pc_after = max(Pc_before, sigma_z)                                          (1)

so that the next pass is judged against ``Pc_after``. On the virgin compression line the
specific volume v = PD / BD (particle over bulk density) falls with the logarithm of the
largest stress the soil has carried,

    v = N - lambda ln Pc,  so  v = v0 - lambda ln(Pc / Pc0)                     (2)

with ``lambda`` the soil's compression index (``Soil.compression_index``) and v0 = PD / BD0 the
specific volume of the undisturbed soil, whose precompression stress is Pc0. The compaction a
series of passes did is therefore a function of the present Pc alone (the steps of eq. 2 add
up along the line), and the bulk density after them is

    BD = PD / v = BD0 v0 / v                                                    (3)

which is seed 001 eq. 29, rho_t = rho_0 H / (H - h), for a layer of thickness H that settled by
h = H (v0 - v) / v0 (mass conservation; :func:`settlement_ratio` gives h / H).

Two simplifications, both documented where the map uses them: SoilFlex writes eq. 2 for the
mean normal stress p, here it is applied to sigma_z, the stress the risk classes compare with
Pc (as in the oedometer tests Pc comes from); and the recompression line's small elastic
change below Pc is not remembered (it recovers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from soilcomp_ros.physics.soil import PARTICLE_DENSITY_KG_M3


def pass_over(pc_pa, stress_pa) -> tuple[np.ndarray, np.ndarray]:
    """Judge a pass against the soil's precompression stress and return its new state, eq. 1.

    Parameters
    ----------
    pc_pa : array_like
        Precompression stress before the pass (Pa, > 0), any shape (e.g. cells x depths).
    stress_pa : array_like
        Largest vertical stress of the pass (Pa, >= 0), broadcastable to ``pc_pa``.

    Returns
    -------
    ratio : numpy.ndarray
        sigma_z / Pc before the pass (-), the ratio the risk classes judge.
    pc_after_pa : numpy.ndarray
        max(Pc, sigma_z) (Pa): the soil is now precompressed to the stress it reached.
    """
    pc = np.asarray(pc_pa)
    stress = np.asarray(stress_pa)
    return stress / pc, np.maximum(pc, stress)


@dataclass(frozen=True)
class CompressionLine:
    """The virgin compression line of a soil, eq. 2, and the bulk density it gives, eq. 3.

    Parameters
    ----------
    compression_index : float
        lambda: fall of the specific volume per unit of ln(Pc) (-), > 0.
    initial_bulk_density_kg_m3 : float
        Dry bulk density BD0 of the undisturbed soil (kg/m^3), below ``particle_density``.
    particle_density_kg_m3 : float
        Particle density PD (kg/m^3), 2650 (quartz) unless measured.
    """

    compression_index: float
    initial_bulk_density_kg_m3: float
    particle_density_kg_m3: float = PARTICLE_DENSITY_KG_M3

    def __post_init__(self) -> None:
        if not (math.isfinite(self.compression_index) and self.compression_index > 0.0):
            raise ValueError(f"compression_index must be finite and > 0, got "
                             f"{self.compression_index!r}")
        if not (math.isfinite(self.particle_density_kg_m3) and
                0.0 < self.initial_bulk_density_kg_m3 < self.particle_density_kg_m3):
            raise ValueError(f"initial_bulk_density_kg_m3 must be in (0, particle density "
                             f"{self.particle_density_kg_m3!r}), got "
                             f"{self.initial_bulk_density_kg_m3!r}")

    @classmethod
    def of(cls, soil) -> CompressionLine | None:
        """Return the line of a ``Soil``, None when it gives no compression index or density."""
        if soil.compression_index is None or soil.bulk_density_kg_m3 is None:
            return None
        return cls(soil.compression_index, soil.bulk_density_kg_m3)

    @property
    def initial_specific_volume(self) -> float:
        """v0 = PD / BD0 (-)."""
        return self.particle_density_kg_m3 / self.initial_bulk_density_kg_m3

    def specific_volume(self, pc0_pa, pc_pa) -> np.ndarray:
        """Return the specific volume v = v0 - lambda ln(Pc / Pc0), eq. 2, never below 1.

        ``pc0_pa`` is the undisturbed soil's Pc and ``pc_pa`` the present one (Pa, >= pc0_pa:
        a soil is never looser than undisturbed), broadcast together.
        """
        pc0, pc = np.asarray(pc0_pa, dtype=float), np.asarray(pc_pa, dtype=float)
        compressed = np.log(np.maximum(pc / pc0, 1.0))
        return np.maximum(self.initial_specific_volume - self.compression_index * compressed,
                          1.0)

    def bulk_density(self, pc0_pa, pc_pa) -> np.ndarray:
        """BD = PD / v (kg/m^3), eq. 3 (seed 001 eq. 29 with h from :meth:`settlement_ratio`)."""
        return self.particle_density_kg_m3 / self.specific_volume(pc0_pa, pc_pa)

    def settlement_ratio(self, pc0_pa, pc_pa) -> np.ndarray:
        """Return h / H = (v0 - v) / v0 (-): how much of its thickness a layer settled."""
        v0 = self.initial_specific_volume
        return (v0 - self.specific_volume(pc0_pa, pc_pa)) / v0
