"""Fluid equations of state: parameter dataclasses and numpy twins.

All three fluid EOS of the paper are of Mie-Grueneisen form

    p(rho, e) = p_ref(rho) + G rho (e - e_ref),     p_ref(rho) = P0 + A mu + B mu^2 + C mu^3,
    mu = rho / rho_ref - 1,

with a constant Grueneisen coefficient G and a constant reference energy e_ref:

============  ========  ===============  =================  ==========  =====
EOS           G         P0               A, B, C            rho_ref     e_ref
============  ========  ===============  =================  ==========  =====
ideal gas     gamma-1   0                0                  1           0
stiffened     gamma-1   -gamma p_inf     0                  1           0
Tillotson     omega     p0               A, B, C            rho0        e0
============  ========  ===============  =================  ==========  =====

so one set of formulas (and one set of Warp functions, kernels/fluid/eos.py) serves
every material and every combination of materials, without branching on the kind:

    e(rho, p)  = e_ref + (p - p_ref(rho)) / (G rho)                  (explicit)
    c^2        = p_ref'(rho) + ((G + 1) p - p_ref(rho)) / rho

Tillotson in tension (mu < 0): the paper gives one polynomial (eq. 21) and it is used
unchanged.  Its cold curve is strictly increasing for all mu (B^2 < 3 A C), so water
carries negative pressure smoothly; the solver limits it with the material's
``p_min`` (default -1e8 Pa here: far below anything these cases produce) and counts
every cell where that floor acts.  Gases have ``p_min`` > 0 (a positivity floor).
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

# The paper's Tillotson water constants (section 2.3, eq. 21).
TILLOTSON_WATER = dict(omega=0.28, A=2.20e9, B=9.54e9, C=1.48e10, e0=3.54e5, p0=1.0e5, rho0=1000.0)

PARAM_COUNT = 8  # columns of the device material table (see MieGruneisen.row)


class Eos(str, enum.Enum):
    """Closed set of fluid equations of state."""

    IDEAL_GAS = "ideal_gas"  # eq. 20
    STIFFENED_GAS = "stiffened_gas"
    TILLOTSON = "tillotson"  # eq. 21


@dataclass(frozen=True)
class MieGruneisen:
    """Resolved EOS constants of one material (see module docstring)."""

    G: float  # Grueneisen coefficient [-]
    P0: float  # reference-curve constant [Pa]
    A: float  # [Pa]
    B: float  # [Pa]
    C: float  # [Pa]
    rho_ref: float  # [kg/m^3]
    e_ref: float  # [J/kg]
    p_min: float  # pressure floor used by the solver [Pa]

    def row(self) -> list[float]:
        """One row of the device material table, in kernel column order."""
        return [self.G, self.P0, self.A, self.B, self.C, self.rho_ref, self.e_ref, self.p_min]

    # ---- numpy twins (vectorised) ---------------------------------------
    def p_ref(self, rho):
        mu = np.asarray(rho, dtype=float) / self.rho_ref - 1.0
        return self.P0 + mu * (self.A + mu * (self.B + mu * self.C))

    def dp_ref(self, rho):
        mu = np.asarray(rho, dtype=float) / self.rho_ref - 1.0
        return (self.A + mu * (2.0 * self.B + 3.0 * mu * self.C)) / self.rho_ref

    def pressure(self, rho, e):
        rho = np.asarray(rho, dtype=float)
        return self.p_ref(rho) + self.G * rho * (np.asarray(e, dtype=float) - self.e_ref)

    def energy(self, rho, p):
        rho = np.asarray(rho, dtype=float)
        return self.e_ref + (np.asarray(p, dtype=float) - self.p_ref(rho)) / (self.G * rho)

    def sound_speed_squared_rp(self, rho, p):
        rho = np.asarray(rho, dtype=float)
        return self.dp_ref(rho) + ((self.G + 1.0) * np.asarray(p, dtype=float) - self.p_ref(rho)) / rho

    def sound_speed(self, rho, e):
        c2 = self.sound_speed_squared_rp(rho, self.pressure(rho, e))
        return np.sqrt(np.where(c2 >= 0.0, c2, np.nan))


def ideal_gas(gamma: float = 1.4, p_min: float = 1.0e-6) -> MieGruneisen:
    """Paper eq. 20, p = (gamma - 1) rho e."""
    return MieGruneisen(gamma - 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, p_min)


def stiffened_gas(gamma: float, p_inf: float, p_min: float | None = None) -> MieGruneisen:
    """p = (gamma - 1) rho e - gamma p_inf (no energy offset)."""
    floor = -p_inf * (1.0 - 1e-9) + 1.0e-6 if p_min is None else p_min
    return MieGruneisen(gamma - 1.0, -gamma * p_inf, 0.0, 0.0, 0.0, 1.0, 0.0, floor)


def tillotson(omega=0.28, A=2.20e9, B=9.54e9, C=1.48e10, e0=3.54e5, p0=1.0e5, rho0=1000.0,
              p_min: float = -1.0e8) -> MieGruneisen:
    """Paper eq. 21: p = p0 + omega rho (e - e0) + A mu + B mu^2 + C mu^3, mu = rho/rho0 - 1."""
    return MieGruneisen(omega, p0, A, B, C, rho0, e0, p_min)


def tillotson_water(p_min: float = -1.0e8) -> MieGruneisen:
    """Tillotson water with the paper's constants."""
    return tillotson(**TILLOTSON_WATER, p_min=p_min)


def material_table(materials: list[MieGruneisen]) -> np.ndarray:
    """(N, PARAM_COUNT) float64 table uploaded to the device."""
    return np.array([m.row() for m in materials], dtype=np.float64)


def density_from_pressure(m: MieGruneisen, p: float, e: float | None = None) -> float:
    """Density at pressure ``p`` on the reference energy e = e_ref (Tillotson: water at rest)."""
    from scipy.optimize import brentq  # lazy: scipy costs ~0.5 s of every process start

    e = m.e_ref if e is None else e
    lo, hi = 1e-3 * m.rho_ref, 10.0 * m.rho_ref
    return float(brentq(lambda r: float(m.pressure(r, e)) - p, lo, hi, xtol=1e-14 * m.rho_ref))


__all__ = ["Eos", "MieGruneisen", "ideal_gas", "stiffened_gas", "tillotson", "tillotson_water",
           "TILLOTSON_WATER", "material_table", "density_from_pressure", "PARAM_COUNT"]
