"""Spherical bubble dynamics: Rayleigh-Plesset, Keller-Herring (paper eq. 15), Gilmore.

State y = (R, dR/dt).  The bubble contains a polytropic gas (eq. 6,
p_g = p_g0 (R0/R)^(3k)) and, optionally, vapour at the liquid's vapour
pressure.  The liquid pressure at the wall is

    p_B = p_g + p_v - 2 sigma / R - 4 mu Rdot / R.

* Rayleigh-Plesset:   R R'' + 3/2 R'^2 = (p_B - p_inf(t)) / rho
* Keller-Herring (eq. 15, first order in Rdot/c):
      (1 - R'/c) R R'' + 3/2 (1 - R'/(3c)) R'^2
          = (1 + R'/c)(p_B - p_enc)/rho + R/(rho c) d(p_B - p_enc)/dt + |u_enc - u_b|^2 / 4
  with p_enc = p_inf(t) for a bubble in a uniform liquid.  The -R/(rho c) dp_enc/dt
  term is Keller-Miksis's (the paper's eq. 15 writes dp_B/dt only; it vanishes under a
  pressure step but not under a smooth drive).  The viscous part of dp_B/dt contains
  R'', so the equation is solved for R'' exactly (it is linear).
* Gilmore (Tait liquid (p + B)/(p_ref + B) = (rho/rho_ref)^n, p_ref the liquid's
  ``tait_reference_pressure``, a property of the liquid, not of the drive):
      (1 - R'/C) R R'' + 3/2 (1 - R'/(3C)) R'^2 = (1 + R'/C) H + (1 - R'/C) R/C dH/dt
  with H the liquid enthalpy difference between the wall and infinity and C the
  sound speed at the wall.

Integration is adaptive (scipy ``solve_ivp``, Radau, which is stiff-capable and
goes through collapse and rebound); the run is cut into independent pieces at
output times and at kinks of the driving pressure, so a restart from any
checkpoint reproduces the uninterrupted run bit for bit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..contracts import BlowUp
from ..driving import DrivingPressure, driving_breakpoints, driving_pressure, driving_pressure_rate
from .options import BubbleModel, SphericalBubbleConfig

RAYLEIGH_FACTOR = 0.914681  # t_c = 0.914681 R0 sqrt(rho / dp) (Rayleigh 1917)


# ------------------------------------------------------------ bubble physics
@dataclass(frozen=True)
class BubbleParams:
    """Resolved constants of one bubble in SI units."""

    R0: float
    p_gas0: float
    k: float
    p_vapor: float
    sigma: float
    mu: float
    rho: float
    c: float
    tait_b: float
    tait_n: float
    p_ref: float

    @classmethod
    def from_case(cls, bubble: SphericalBubbleConfig, liquid, p_ref: float | None = None) -> "BubbleParams":
        """``p_ref``: Tait reference pressure [Pa]; None takes the liquid's ``tait_reference_pressure``."""
        if p_ref is None:
            p_ref = float(getattr(liquid, "tait_reference_pressure", 101325.0))
        pv = liquid.vapor_pressure if bubble.include_vapor else 0.0
        sigma = liquid.surface_tension if bubble.include_surface_tension else 0.0
        mu = liquid.viscosity if bubble.include_viscosity else 0.0
        if bubble.equilibrium_pressure is not None:
            # mechanical equilibrium at rest: p_g0 + p_v - 2 sigma / R0 = p_eq
            p_gas0 = bubble.equilibrium_pressure + 2.0 * sigma / bubble.R0 - pv
        else:
            p_gas0 = float(bubble.p_gas0)
        return cls(bubble.R0, p_gas0, bubble.polytropic_k, pv, sigma, mu, liquid.density,
                   liquid.sound_speed, liquid.tait_b, liquid.tait_n, p_ref)

    def gas_pressure(self, R):
        # abs(): implicit-solver trial points may step past R = 0 during an empty collapse
        return self.p_gas0 * (self.R0 / np.abs(np.asarray(R))) ** (3.0 * self.k)

    def wall_pressure(self, R, Rdot):
        """Liquid pressure at the bubble wall p_B [Pa]."""
        return self.gas_pressure(R) + self.p_vapor - 2.0 * self.sigma / R - 4.0 * self.mu * Rdot / R


def rp_accel(R, Rdot, p_enc, prm: BubbleParams):
    """R'' of Rayleigh-Plesset [m/s^2]; works on numpy arrays."""
    return ((prm.wall_pressure(R, Rdot) - p_enc) / prm.rho - 1.5 * Rdot**2) / R


def keller_herring_accel(R, Rdot, p_enc, prm: BubbleParams, *, c=None, rho=None, slip2=0.0, dp_enc_dt=0.0):
    """R'' of the Keller-Herring/Miksis form of eq. 15 (vectorised for the nuclei module).

    ``p_enc`` is the pressure encountered by the bubble [Pa], ``dp_enc_dt`` its time
    derivative [Pa/s] (Keller-Miksis term -R/(rho c) dp_enc/dt; 0 leaves eq. 15 as
    printed), ``slip2`` the squared slip speed |u_enc - u_b|^2 [m^2/s^2], ``c``/``rho``
    the local mixture sound speed and density (default: the liquid's).
    """
    c = prm.c if c is None else c
    rho = prm.rho if rho is None else rho
    pg = prm.gas_pressure(R)
    pB = pg + prm.p_vapor - 2.0 * prm.sigma / R - 4.0 * prm.mu * Rdot / R
    # dp_B/dt without the R'' part of the viscous term: that part moves left.
    dpB_known = -3.0 * prm.k * pg * Rdot / R + 2.0 * prm.sigma * Rdot / R**2 + 4.0 * prm.mu * Rdot**2 / R**2
    lhs = (1.0 - Rdot / c) * R + 4.0 * prm.mu / (rho * c)
    rhs = ((1.0 + Rdot / c) * (pB - p_enc) / rho - 1.5 * (1.0 - Rdot / (3.0 * c)) * Rdot**2
           + R / (rho * c) * (dpB_known - dp_enc_dt) + 0.25 * slip2)
    return rhs / lhs


def gilmore_accel(R, Rdot, p_inf, prm: BubbleParams):
    """R'' of Gilmore's equation with a Tait liquid referenced at (p_ref, rho)."""
    B, n = prm.tait_b, prm.tait_n
    pg = prm.gas_pressure(R)
    pB = pg + prm.p_vapor - 2.0 * prm.sigma / R - 4.0 * prm.mu * Rdot / R
    a_t = (prm.p_ref + B) / prm.rho**n  # (p + B) = a_t rho^n
    rho_inf = ((p_inf + B) / a_t) ** (1.0 / n)
    rho_B = ((pB + B) / a_t) ** (1.0 / n)
    H = n / (n - 1.0) * a_t ** (1.0 / n) * ((pB + B) ** ((n - 1.0) / n) - (p_inf + B) ** ((n - 1.0) / n))
    c_inf2 = n * (p_inf + B) / rho_inf
    C = math.sqrt(max(c_inf2 + (n - 1.0) * H, 1e-30)) if np.ndim(H) == 0 else np.sqrt(c_inf2 + (n - 1.0) * H)
    dpB_known = -3.0 * prm.k * pg * Rdot / R + 2.0 * prm.sigma * Rdot / R**2 + 4.0 * prm.mu * Rdot**2 / R**2
    # dH/dt = (dp_B/dt) / rho_B; its viscous R'' part moves to the left side.
    f = (1.0 - Rdot / C) * R / C
    lhs = (1.0 - Rdot / C) * R + f * 4.0 * prm.mu / (R * rho_B)
    rhs = (1.0 + Rdot / C) * H - 1.5 * (1.0 - Rdot / (3.0 * C)) * Rdot**2 + f * dpB_known / rho_B
    return rhs / lhs


def rp_energy(R, Rdot, prm: BubbleParams, p_inf: float):
    """Mechanical energy of an inviscid RP bubble in a constant p_inf [J].

    Kinetic energy of the liquid 2 pi rho R^3 Rdot^2, work against p_inf, gas
    internal energy and surface energy; conserved when mu = 0 and p_inf is constant.
    """
    V = 4.0 / 3.0 * np.pi * R**3
    V0 = 4.0 / 3.0 * np.pi * prm.R0**3
    if abs(prm.k - 1.0) < 1e-12:
        gas = -prm.p_gas0 * V0 * np.log(V / V0)
    else:
        gas = prm.p_gas0 * V0 * ((V0 / V) ** (prm.k - 1.0) - 1.0) / (prm.k - 1.0)
    return 2 * np.pi * prm.rho * R**3 * Rdot**2 + (p_inf - prm.p_vapor) * V + gas + 4 * np.pi * prm.sigma * R**2


def minnaert_frequency(R0: float, p0: float, rho: float, k: float = 1.4) -> float:
    """Natural frequency [Hz] of a gas bubble, no surface tension or viscosity."""
    return math.sqrt(3.0 * k * p0 / rho) / (2.0 * math.pi * R0)


def rayleigh_time(R0: float, dp: float, rho: float) -> float:
    """Collapse time [s] of an empty cavity under a constant pressure difference dp."""
    return RAYLEIGH_FACTOR * R0 * math.sqrt(rho / dp)


# ------------------------------------------------------------------ solver
class SphericalBubble:
    """Integrates one bubble piecewise; keeps the R extrema it meets."""

    def __init__(self, bubble: SphericalBubbleConfig, liquid, driving: DrivingPressure):
        self.cfg, self.driving = bubble, driving
        self.prm = BubbleParams.from_case(bubble, liquid)
        prm = self.prm
        if bubble.model == BubbleModel.KELLER_HERRING:
            def rhs(t, y):  # Keller-Miksis: with the drive's analytic dp_inf/dt
                return (y[1], keller_herring_accel(y[0], y[1], driving_pressure(driving, t), prm,
                                                   dp_enc_dt=driving_pressure_rate(driving, t)))
        else:
            accel = {BubbleModel.RAYLEIGH_PLESSET: rp_accel, BubbleModel.GILMORE: gilmore_accel}[bubble.model]

            def rhs(t, y):
                return (y[1], accel(y[0], y[1], driving_pressure(driving, t), prm))

        self._rhs = rhs
        self.y = np.array([bubble.R0, bubble.Rdot0], dtype=float)
        self.extrema: list[tuple[float, float, float]] = []  # (t, R, +1 max / -1 min)
        self.collapsed_at: float | None = None  # empty cavity reached ~zero radius
        self.breaks = driving_breakpoints(driving)

    def advance(self, t: float, dt: float) -> None:
        """Integrate from t to t + dt (pieces split at driving kinks)."""
        if self.collapsed_at is not None:
            return
        cuts = [t] + [b for b in self.breaks if t < b < t + dt] + [t + dt]
        for a, b in zip(cuts, cuts[1:]):
            self._piece(a, b)
            if self.collapsed_at is not None:
                return

    def _piece(self, a: float, b: float) -> None:
        R0 = self.cfg.R0

        def turn(t, y):
            return y[1]

        turn.direction = 0

        def crushed(t, y):  # empty cavity: stop where R is 1e-4 R0 (t_c error ~1e-10 relative)
            return y[0] - 1e-4 * R0

        crushed.terminal = True
        crushed.direction = -1
        from scipy.integrate import solve_ivp  # lazy: half a second of every process start

        sol = solve_ivp(self._rhs, (a, b), self.y, method="Radau", rtol=self.cfg.rtol,
                        atol=[self.cfg.atol_radius, self.cfg.atol_radius / max(b - a, 1e-30)],
                        events=[turn, crushed], dense_output=False)
        if sol.status < 0:
            raise RuntimeError(f"bubble: integrator failed at t = {sol.t[-1]:.6e} s: {sol.message}")
        for te, ye in zip(sol.t_events[0], sol.y_events[0]):
            if te <= a:
                continue
            acc = self._rhs(te, ye)[1]
            self.extrema.append((float(te), float(ye[0]), 1.0 if acc < 0 else -1.0))
        if len(sol.t_events[1]):
            self.collapsed_at = float(sol.t_events[1][0])
            self.y = np.array([1e-4 * R0, 0.0])
            return
        self.y = sol.y[:, -1].copy()
        if not np.all(np.isfinite(self.y)) or self.y[0] <= 0:
            raise BlowUp("bubble", -1, b, "bubble wall", f"non-physical state R={self.y[0]!r}")

    def first_max_and_collapse(self):
        """(t_Rmax, R_max, t_collapse, R_min) of the first growth/collapse cycle (NaN if absent)."""
        mx = next(((t, R) for t, R, s in self.extrema if s > 0), (math.nan, math.nan))
        mn = next(((t, R) for t, R, s in self.extrema if s < 0 and t > mx[0]), (math.nan, math.nan))
        return mx[0], mx[1], mn[0], mn[1]
