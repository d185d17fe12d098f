"""The spherical bubble as a module of the coupling loop (``Case.bubble``)."""
from __future__ import annotations

import math

import numpy as np

from ..driving import driving_pressure
from ..io.plots import plot_bubble_history
from .ode import SphericalBubble, rayleigh_time


class SphericalBubbleModule:
    """Adapter for Simulation (see gpucav/simulation.py)."""

    name = "bubble"
    #: max_dt is always inf and step() reads no other module: the loop may hand it the fluid's dt sequence
    #: after a run of device-clock fluid steps (gpucav.simulation, fluid.clock = device), same calls, same order
    replays_fluid_dt = True
    units = {"R": "m", "Rdot": "m/s", "p_inf": "Pa", "p_gas": "Pa", "p_wall": "Pa"}

    def __init__(self, case):
        self.case = case
        self.solver = SphericalBubble(case.bubble, case.liquid, case.driving)

    def max_dt(self, t: float) -> float:
        return math.inf

    def step(self, t: float, dt: float) -> None:
        self.solver.advance(t, dt)

    def sample(self, t: float) -> dict[str, float]:
        R, Rdot = self.solver.y
        prm = self.solver.prm
        return {"R": R, "Rdot": Rdot, "p_inf": driving_pressure(self.case.driving, t),
                "p_gas": float(prm.gas_pressure(R)), "p_wall": float(prm.wall_pressure(R, Rdot))}

    def state_dict(self) -> dict[str, np.ndarray]:
        ext = np.array(self.solver.extrema, dtype=float).reshape(-1, 3)
        col = np.nan if self.solver.collapsed_at is None else self.solver.collapsed_at
        return {"y": self.solver.y.copy(), "extrema": ext, "collapsed_at": np.array(col)}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        self.solver.y = np.asarray(state["y"], dtype=float).copy()
        self.solver.extrema = [tuple(map(float, r)) for r in np.asarray(state["extrema"]).reshape(-1, 3)]
        col = float(state["collapsed_at"])
        self.solver.collapsed_at = None if math.isnan(col) else col

    def summary(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        s = self.solver
        t_max, R_max, t_min, R_min = s.first_max_and_collapse()
        out: dict[str, tuple[float, str]] = {"p_gas0": (s.prm.p_gas0, "Pa")}
        if math.isfinite(R_max):
            out.update({"R_max": (R_max, "m"), "t_R_max": (t_max, "s"),
                        "p_gas_at_R_max": (float(s.prm.gas_pressure(R_max)), "Pa")})
        if math.isfinite(R_min):
            out.update({"t_first_collapse": (t_min, "s"), "R_min": (R_min, "m")})
        if s.collapsed_at is not None:
            dp = driving_pressure(self.case.driving, s.collapsed_at) - s.prm.p_vapor
            t_ray = rayleigh_time(self.case.bubble.R0, dp, s.prm.rho)
            out.update({"t_collapse": (s.collapsed_at, "s"), "t_rayleigh": (t_ray, "s"),
                        "t_collapse_over_t_rayleigh": (s.collapsed_at / t_ray, "1")})
        return out

    def plots(self, out_dir, series):
        return [plot_bubble_history(out_dir / "bubble_R_p.png", series, title=self.case.name)]


def make_module(case, device=None) -> SphericalBubbleModule:
    """The bubble ODE runs on the host whatever the device."""
    return SphericalBubbleModule(case)
