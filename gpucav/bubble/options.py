"""The spherical bubble's Case section (``Case.bubble``)."""
from __future__ import annotations

import enum
from dataclasses import dataclass

from ..schema import in_range, positive


class BubbleModel(str, enum.Enum):
    """Spherical bubble equation."""

    RAYLEIGH_PLESSET = "rayleigh_plesset"
    KELLER_HERRING = "keller_herring"  # eq. 15 of the paper
    GILMORE = "gilmore"


@dataclass(frozen=True)
class SphericalBubbleConfig:
    """One spherical bubble (radial ODE, gpucav/bubble/ode.py)."""

    model: BubbleModel = BubbleModel.RAYLEIGH_PLESSET
    R0: float = 10e-6  # initial radius [m]
    Rdot0: float = 0.0  # initial wall velocity [m/s]
    equilibrium_pressure: float | None = 1.0e6  # liquid pressure the nucleus is in equilibrium with at R0 [Pa]; sets p_gas0
    p_gas0: float | None = None  # gas pressure at R0 [Pa]; used when equilibrium_pressure is None
    polytropic_k: float = 1.4  # polytropic exponent k of eq. 6 (1 isothermal .. 1.4 adiabatic) [-]
    include_vapor: bool = True  # add the liquid's vapour pressure inside the bubble
    include_surface_tension: bool = True
    include_viscosity: bool = True
    rtol: float = 1e-9  # ODE relative tolerance [-]
    atol_radius: float = 1e-15  # absolute tolerance on R [m]

    def problems(self) -> list[str]:
        p = positive(self.R0, "R0", "m") + in_range(self.polytropic_k, "polytropic_k", 1.0, 5.0 / 3.0)
        if self.equilibrium_pressure is None and self.p_gas0 is None:
            p.append("p_gas0: set either equilibrium_pressure or p_gas0")
        if self.p_gas0 is not None and self.p_gas0 < 0:
            p.append(f"p_gas0: must be >= 0 Pa, got {self.p_gas0}")
        return p + in_range(self.rtol, "rtol", 1e-14, 1e-3)
