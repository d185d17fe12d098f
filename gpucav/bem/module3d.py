"""Simulation adapter for the 3D triangular-panel BEM bubble (contract: docs/CONTRIBUTING-modules.md).

:class:`Bem3DModule` drives :class:`gpucav.bem.panel3d.Bem3DSolver` for a Case whose
``bem.geometry`` is '3d' (gpucav.bem.adapter.make_module picks it): constants from
``case.bem`` / ``case.liquid`` (gpucav.bem.physics), p_inf(t) from ``case.driving``, the
Blasius background flow from ``case.bem.shear``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..contracts import BlowUp
from ..driving import driving_breakpoints, driving_pressure
from ..io.plots import figure, save_figure
from . import mesh3d
from .panel3d import Bem3DSolver, blasius_flow
from .physics import resolve_physics

STOP_CODES = {"running": 0.0, "handoff": 1.0, "jet_impact": 2.0, "wall_contact": 3.0, "collapsed": 4.0,
              "mesh_folded": 5.0}
_SERIES = ("R_eq", "z_top", "z_bottom", "centroid_x", "centroid_z", "jet_gap", "jet_tip_velocity", "jet_velocity",
           "jet_angle", "jet_exists", "p_bubble", "p_inf", "p_wall", "wall_gap", "kelvin_impulse_z", "bem_dt")


class Bem3DModule:
    """One Simulation module around :class:`Bem3DSolver` (mesh frequency:
    ``case.bem.mesh_frequency`` if that field exists, else 6 = 362 nodes)."""

    name = "bem"
    units = {"R_eq": "m", "z_top": "m", "z_bottom": "m", "centroid_x": "m", "centroid_z": "m", "jet_gap": "m",
             "jet_tip_velocity": "m/s", "jet_velocity": "m/s", "jet_angle": "deg", "jet_exists": "1",
             "p_bubble": "Pa", "p_inf": "Pa", "p_wall": "Pa", "wall_gap": "m", "kelvin_impulse_z": "N s",
             "bem_dt": "s", "bem_steps": "1", "bem_stop": "1"}

    def __init__(self, case, device=None):
        b = case.bem
        self.case, self.cfg = case, b
        ph = resolve_physics(case)
        self._drive = lambda t: float(driving_pressure(case.driving, t))
        self.breaks = sorted(driving_breakpoints(case.driving))
        sh = b.shear
        self.solver = Bem3DSolver(
            R0=b.R0, centre=(0.0, 0.0, b.standoff if b.standoff is not None else 0.0), wall=ph.wall,
            p_gas0=ph.p_gas0, p_inf=self._drive, polytropic_k=ph.k, p_vapour=ph.p_vapor, surface_tension=ph.sigma,
            rho=ph.rho, V_bas=blasius_flow(sh.edge_velocity, sh.thickness) if sh.edge_velocity > 0 else None,
            mesh_frequency=int(getattr(b, "mesh_frequency", 6)), cfl=b.move_step,
            # b.smooth_every is the axisymmetric 5-point filter's period; the 3D mesh relies on
            # tangential relaxation (Taubin filtering stays off unless asked for explicitly)
            smooth_every=0, device=getattr(device, "warp", None) or "cpu")
        self.probes = np.array([[r, 0.0, 0.0] for r in b.wall_probe_radii]) if ph.wall else np.zeros((0, 3))
        self.stop, self.R_max, self.t_R_max = "running", b.R0, 0.0
        self.history: dict[str, list[float]] = {k: [] for k in ("t",) + _SERIES}
        self.contours: list[tuple[float, np.ndarray]] = []
        self._record(0.0)

    def max_dt(self, t: float) -> float:
        if self.stop != "running":
            return np.inf
        dt = self.solver.max_dt()
        nxt = [x for x in self.breaks if x > t * (1 + 1e-12) + 1e-30]
        return min(dt, nxt[0] - t) if nxt else dt

    def step(self, t: float, dt: float) -> None:
        s, end = self.solver, t + dt
        while self.stop == "running" and s.t < end - 1e-12 * max(abs(end), 1e-30):
            h = min(s.max_dt(), end - s.t)
            try:
                if h < self.cfg.dt_min and end - s.t > self.cfg.dt_min:
                    raise FloatingPointError(f"time step {h:.3e} s below dt_min")
                s.step(h)
            except (FloatingPointError, ValueError, np.linalg.LinAlgError) as e:
                raise BlowUp("bem", s.step_count, s.t, "bubble surface", str(e)) from e
            self._record(h)

    def _record(self, dt: float) -> None:
        s, b = self.solver, self.cfg
        r_eq = s.equivalent_radius()
        if r_eq > self.R_max:
            self.R_max, self.t_R_max = r_eq, s.t
        jet = s.jet() if s.t > self.t_R_max else None
        c = s.centroid()
        gap = s.min_wall_gap()
        p_wall = s.field_pressure(self.probes)[0] if len(self.probes) and gap > 0 else np.nan
        row = {"t": s.t, "R_eq": r_eq, "z_top": s.nodes[:, 2].max(), "z_bottom": s.nodes[:, 2].min(),
               "centroid_x": c[0], "centroid_z": c[2], "jet_gap": jet.gap if jet else np.nan,
               "jet_tip_velocity": -jet.tip_velocity[2] if jet else np.nan,
               "jet_velocity": jet.v_mom if jet else np.nan, "jet_angle": jet.angle_deg if jet else np.nan,
               "jet_exists": float(jet is not None), "p_bubble": s.p_gas + s.p_v, "p_inf": self._drive(s.t),
               "p_wall": p_wall, "wall_gap": gap, "kelvin_impulse_z": s.kelvin_impulse()[2], "bem_dt": dt}
        for k in self.history:
            self.history[k].append(float(row[k]))
        if s.step_count % b.contour_every == 0:
            self.contours.append((s.t, s.nodes.copy()))
        if jet is not None and jet.gap < b.handoff_fraction * self.R_max and b.stop_at_handoff:
            self.stop = "handoff"
        elif jet is not None and jet.gap < b.impact_fraction * self.R_max:
            self.stop = "jet_impact"
        elif s.inverted_panels():
            # a folded mesh gives no trustworthy next step; after a jet this is its impact
            self.stop = "jet_impact" if jet is not None or np.any(np.asarray(self.history["jet_exists"]) > 0) \
                else "mesh_folded"
        elif gap <= 0:
            self.stop = "wall_contact"
        elif r_eq < 0.02 * self.R_max:
            self.stop = "collapsed"

    def handoff_ready(self) -> bool:
        """The compressible hand-off takes an axisymmetric (r, z) state; not offered from 3D."""
        return False

    def handoff_state(self, *, now: bool = False) -> None:  # see handoff_ready
        return None

    def sample(self, t: float) -> dict[str, float]:
        out = {k: v[-1] for k, v in self.history.items() if k != "t"}
        out.update(bem_steps=float(self.solver.step_count), bem_stop=STOP_CODES[self.stop])
        return out

    def state_dict(self) -> dict[str, np.ndarray]:
        st = {f"solver_{k}": v for k, v in self.solver.state_dict().items()}
        st.update({f"history_{k}": np.asarray(v) for k, v in self.history.items()})
        st["stop"] = np.array(STOP_CODES[self.stop])
        st["R_max"] = np.array([self.R_max, self.t_R_max])
        return st

    def load_state_dict(self, st: dict[str, np.ndarray]) -> None:
        self.solver.load_state_dict({k[7:]: v for k, v in st.items() if k.startswith("solver_")})
        self.history = {k: np.asarray(st[f"history_{k}"]).tolist() for k in self.history}
        self.stop = next(k for k, v in STOP_CODES.items() if v == float(st["stop"]))
        self.R_max, self.t_R_max = (float(x) for x in st["R_max"])

    def summary(self, series) -> dict[str, tuple[float, str]]:
        h = {k: np.asarray(v) for k, v in self.history.items()}
        out = {"bem_R_max": (self.R_max, "m"), "bem_t_R_max": (self.t_R_max, "s"),
               "bem_steps": (float(self.solver.step_count), "1"), "bem_stop_code": (STOP_CODES[self.stop], "1"),
               "bem_t_stop": (self.solver.t, "s"), "bem_node_count": (float(len(self.solver.nodes)), "1")}
        if self.solver.wall:
            out["bem_min_wall_gap"] = (float(np.min(h["wall_gap"])), "m")
        jet = h["jet_exists"] > 0
        if jet.any():
            out["bem_t_jet_formed"] = (float(h["t"][jet][0]), "s")
            out["bem_jet_tip_velocity_final"] = (float(h["jet_tip_velocity"][jet][-1]), "m/s")
            out["bem_jet_velocity_final"] = (float(h["jet_velocity"][jet][-1]), "m/s")
            out["bem_jet_angle_final"] = (float(h["jet_angle"][jet][-1]), "deg")
        return out

    def vtk_datasets(self, t: float) -> dict:
        import pyvista as pv  # optional heavy dependency, only for VTK output

        s = self.solver
        poly = pv.PolyData(s.nodes, np.hstack([np.full((len(s.tris), 1), 3), s.tris]).ravel())
        poly.point_data["phi"] = s.phi
        poly.point_data["velocity"] = s.velocity
        return {"bem_surface": poly}

    def plots(self, out_dir, series) -> list:
        h = {k: np.asarray(v) for k, v in self.history.items()}
        fig, ax = figure(1, 3, figsize=(13, 4))
        for tt, nodes in self.contours + [(self.solver.t, self.solver.nodes)]:
            for seg in mesh3d.plane_section(nodes, self.solver.tris, axis=1):
                ax[0].plot(seg[:, 0] * 1e6, seg[:, 2] * 1e6, "k-", lw=0.5)
        ax[0].set(aspect="equal", xlabel="x [um]", ylabel="z [um]", title="sections y = 0")
        ax[1].plot(h["t"] * 1e6, h["R_eq"] * 1e6)
        ax[1].set(xlabel="t [us]", ylabel="R_eq [um]")
        ax[2].plot(h["t"] * 1e6, h["jet_velocity"], label="V_mom (eq. 33)")
        ax[2].plot(h["t"] * 1e6, h["jet_tip_velocity"], label="tip")
        ax[2].set(xlabel="t [us]", ylabel="jet velocity [m/s]")
        ax[2].legend()
        path = Path(out_dir) / "bem3d.png"
        save_figure(fig, path)
        return [path]


__all__ = ["Bem3DModule", "STOP_CODES"]
