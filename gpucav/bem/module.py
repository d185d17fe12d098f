"""Simulation adapter for the axisymmetric BEM bubble (contract: docs/CONTRIBUTING-modules.md)."""
from __future__ import annotations

import logging
import math

import numpy as np

from ..contracts import BlowUp, HandoffState
from ..driving import driving_breakpoints, driving_pressure
from .axisym import AxisymmetricBubble, Numerics, field_eval
from .handoff_fields import handoff_state, state_from_nodes
from .jet import jet_state, kelvin_impulse_z, momentum_jet_velocity
from .output import make_plots, surface_polydata
from .physics import resolve_physics


log = logging.getLogger(__name__)

# why the BEM stopped advancing (stored as a float code in checkpoints and summary.json)
STOP_CODES = {"running": 0.0, "handoff": 1.0, "jet_impact": 2.0, "wall_contact": 3.0, "collapsed": 4.0}
# jet_velocity: eq. 33 over the paper's jet volume (reversed-curvature part of the far side, see jet.py);
# jet_velocity_rim: eq. 33 over the wider volume closed at the rim; jet_concave: the pole is concave
HISTORY_KEYS = ("t", "R_eq", "z_top", "z_bottom", "jet_gap", "jet_tip_velocity", "jet_velocity", "jet_velocity_rim",
                "jet_exists", "jet_concave", "p_bubble", "p_inf", "p_wall", "wall_gap", "kelvin_impulse_z", "dt")
SAMPLE_KEYS = HISTORY_KEYS[1:-1]


class BemModule:
    """Axisymmetric boundary-element bubble: one Simulation module."""

    name = "bem"
    units = {"R_eq": "m", "z_top": "m", "z_bottom": "m", "jet_gap": "m", "jet_tip_velocity": "m/s",
             "jet_velocity": "m/s", "jet_velocity_rim": "m/s", "jet_exists": "1", "jet_concave": "1",
             "p_bubble": "Pa", "p_inf": "Pa", "p_wall": "Pa",
             "wall_gap": "m", "kelvin_impulse_z": "N s", "bem_dt": "s", "bem_steps": "1", "bem_stop": "1"}

    def __init__(self, case, device=None):
        self.case, self.cfg, self.device = case, case.bem, device
        b = self.cfg
        self.phys = resolve_physics(case)
        zc = b.standoff if b.standoff is not None else 0.0
        num = Numerics(n_gauss=b.quad_points, phi_step=b.phi_step, move_step=b.move_step,
                       smooth_every=b.smooth_every, regrid_every=b.regrid_every,
                       curvature_weight=b.regrid_curvature_weight)
        self.solver = AxisymmetricBubble.sphere(b.R0, zc, b.node_count, self.phys, self._p_inf, Rdot0=b.Rdot0,
                                                numerics=num)
        self.breaks = sorted(driving_breakpoints(case.driving))
        self.probes = np.asarray(b.wall_probe_radii, dtype=float)
        self.stop = "running"
        self.R_max, self.t_R_max = b.R0, 0.0
        self.t_jet_formed = math.nan  # rim criterion (jet_threshold): hand-off / impact triggers use it
        # start of the paper's jet: first step with a concave pole moving toward the wall and a jet volume
        # large enough for eq. 33 (the pole also flickers concave around R_max, with no volume to speak of)
        self.t_jet_concave = math.nan
        self.history: dict[str, list[float]] = {k: [] for k in HISTORY_KEYS}
        self.probe_history: list[np.ndarray] = []
        self.contours: list[tuple[float, np.ndarray, np.ndarray]] = []
        self._handoff: dict | None = None
        self._last: dict[str, float] = {}
        self._record(dt=0.0)

    def _p_inf(self, t: float) -> float:
        return float(driving_pressure(self.case.driving, t))

    # ------------------------------------------------------------ contract
    def max_dt(self, t: float) -> float:
        if self.stop != "running":
            return math.inf
        dt = self.solver.stable_dt()
        nxt = [b for b in self.breaks if b > t * (1 + 1e-12) + 1e-30]
        if nxt:
            dt = min(dt, nxt[0] - t)
        return dt

    def step(self, t: float, dt: float) -> None:
        end = t + dt
        s = self.solver
        while self.stop == "running" and s.t < end - 1e-12 * max(abs(end), 1e-30):
            try:
                h = min(s.stable_dt(), end - s.t)
                if h < self.cfg.dt_min and end - s.t > self.cfg.dt_min:
                    self._blowup(f"time step {h:.3e} s below dt_min")
                s.rk4(h)
                self._check_finite()
                self._record(dt=h)
            except (FloatingPointError, ValueError, np.linalg.LinAlgError) as e:
                self._blowup(str(e))
        # once stopped the surface stays frozen at its own time (the loop's clock runs on)

    def _blowup(self, what: str):
        raise BlowUp("bem", self.solver.steps, self.solver.t, "bubble surface", what)

    def _check_finite(self) -> None:
        s = self.solver
        if not (np.all(np.isfinite(s.r)) and np.all(np.isfinite(s.z)) and np.all(np.isfinite(s.phi))):
            bad = int(np.nonzero(~(np.isfinite(s.r) & np.isfinite(s.z) & np.isfinite(s.phi)))[0][0])
            self._blowup(f"non-finite node state at node {bad}")

    # --------------------------------------------------------- diagnostics
    def _record(self, dt: float) -> None:
        s, b = self.solver, self.cfg
        ev = s.current()
        R_eq = s.equivalent_radius(ev)
        if R_eq > self.R_max:
            self.R_max, self.t_R_max = R_eq, s.t
        js = jet_state(ev.geo, ev.uz[0], b.jet_threshold, R_eq)
        vmom = momentum_jet_velocity(ev.geo, ev.phi, ev.q, js, wall=self.phys.wall, n_gauss=b.quad_points,
                                     edge="curvature")
        vrim = momentum_jet_velocity(ev.geo, ev.phi, ev.q, js, wall=self.phys.wall, n_gauss=b.quad_points,
                                     edge="rim")
        if js.exists and math.isnan(self.t_jet_formed):
            self.t_jet_formed = s.t
        if math.isfinite(vmom) and js.tip_velocity > 0 and math.isnan(self.t_jet_concave):
            self.t_jet_concave = s.t
        wall_gap = ev.geo.min_z() if self.phys.wall else math.inf
        p_probe = np.full(self.probes.size, math.nan)
        if self.probes.size and wall_gap > 0:
            sol = s.field_solution(ev)
            p_probe = field_eval(sol, self.probes, np.zeros_like(self.probes), rho=self.phys.rho, wall=True,
                                 n_gauss=b.quad_points)[2]
        row = {"t": s.t, "R_eq": R_eq, "z_top": float(ev.geo.z[0]), "z_bottom": float(ev.geo.z[-1]),
               "jet_gap": js.gap, "jet_tip_velocity": js.tip_velocity, "jet_velocity": vmom,
               "jet_velocity_rim": vrim, "jet_exists": float(js.exists), "jet_concave": float(js.concave),
               "p_bubble": ev.p_bubble, "p_inf": ev.p_inf,
               "p_wall": float(p_probe[0]) if p_probe.size else math.nan, "wall_gap": wall_gap,
               "kelvin_impulse_z": kelvin_impulse_z(ev.geo, ev.phi, self.phys.rho), "dt": dt}
        for k in HISTORY_KEYS:
            self.history[k].append(float(row[k]))
        self.probe_history.append(p_probe)
        self._last = row
        if s.steps % b.contour_every == 0:
            self.contours.append((s.t, s.r.copy(), s.z.copy()))
        # stop / hand-off conditions
        if js.exists and js.gap < b.handoff_fraction * self.R_max and self._handoff is None:
            self._handoff = self._snapshot(ev, js)
            self._handoff.jet_velocity = vmom
            self._handoff.jet_velocity_rim = vrim
            log.info("bem: hand-off state at t = %.6e s (jet gap %.3e m)", s.t, js.gap)
            if b.stop_at_handoff:
                self._finish("handoff")
        if self.stop == "running" and js.exists and js.gap < b.impact_fraction * self.R_max:
            self._finish("jet_impact")
        if self.stop == "running" and wall_gap <= 0:
            self._finish("wall_contact")
        if self.stop == "running" and R_eq < 0.02 * self.R_max:
            self._finish("collapsed")

    def _finish(self, why: str) -> None:
        self.stop = why
        s = self.solver
        if not self.contours or self.contours[-1][0] != s.t:
            self.contours.append((s.t, s.r.copy(), s.z.copy()))
        log.info("bem: stopped (%s) at t = %.6e s after %d steps", why, s.t, s.steps)

    def _snapshot(self, ev, js) -> HandoffState:
        s = self.solver
        return handoff_state(s.field_solution(ev), ev, js, t=s.t, R_eq=s.equivalent_radius(ev), R_max=self.R_max,
                             phys=self.phys, n_gauss=self.cfg.quad_points)

    def handoff_ready(self) -> bool:
        """True once the hand-off trigger has fired (the coupling loop polls this)."""
        return self._handoff is not None

    def handoff_state(self, *, now: bool = False) -> HandoffState | None:
        """Bubble state for the compressible solver (None until the hand-off trigger fired).

        See gpucav.contracts.HandoffState (meridian nodes, surface data, the liquid field
        evaluator, the densely sampled spline and the gas reference).  ``now`` builds one from
        the present state instead.
        """
        if now:
            ev = self.solver.current()
            js = jet_state(ev.geo, ev.uz[0], self.cfg.jet_threshold, self.solver.equivalent_radius(ev))
            return self._snapshot(ev, js)
        return self._handoff

    def sample(self, t: float) -> dict[str, float]:
        row = self._last
        out = {k: row[k] for k in SAMPLE_KEYS}
        out.update(bem_dt=row["dt"], bem_steps=float(self.solver.steps), bem_stop=STOP_CODES[self.stop])
        return out

    # ---------------------------------------------------------- checkpoint
    def state_dict(self) -> dict[str, np.ndarray]:
        s = self.solver
        st = {"r": s.r.copy(), "z": s.z.copy(), "phi": s.phi.copy(), "t": np.array(s.t),
              "steps": np.array(s.steps), "stop": np.array(STOP_CODES[self.stop]),
              "R_max": np.array([self.R_max, self.t_R_max, self.t_jet_formed, self.t_jet_concave])}
        for k, v in self.history.items():
            st[f"history_{k}"] = np.asarray(v)
        st["probe_history"] = np.asarray(self.probe_history).reshape(len(self.probe_history), -1)
        if self._handoff is not None:  # rebuilt from the nodes on restart
            h = self._handoff
            st["handoff_rzphi"] = np.stack([h.r, h.z, h.phi])
            st["handoff_t"] = np.array([h.t, h.R_max])
        if self.contours:
            st["contour_t"] = np.array([c[0] for c in self.contours])
            st["contour_n"] = np.array([c[1].size for c in self.contours])
            st["contour_rz"] = np.concatenate([np.c_[c[1], c[2]] for c in self.contours])
        return st

    def load_state_dict(self, st: dict[str, np.ndarray]) -> None:
        s = self.solver
        s.r, s.z, s.phi = (np.asarray(st[k], dtype=float).copy() for k in ("r", "z", "phi"))
        s.t, s.steps = float(st["t"]), int(st["steps"])
        s._invalidate()
        code = float(st["stop"])
        self.stop = next(k for k, v in STOP_CODES.items() if v == code)
        rm = [float(x) for x in st["R_max"]] + [math.nan]  # checkpoints before t_jet_concave hold three
        self.R_max, self.t_R_max, self.t_jet_formed, self.t_jet_concave = rm[:4]
        n = np.asarray(st["history_t"]).size  # keys added later are NaN in older checkpoints
        self.history = {k: list(np.asarray(st.get(f"history_{k}", np.full(n, np.nan))).tolist()) for k in HISTORY_KEYS}
        self.probe_history = list(np.asarray(st["probe_history"]))
        self.contours = []
        if "contour_t" in st:
            rz = np.asarray(st["contour_rz"])
            off = np.concatenate([[0], np.cumsum(st["contour_n"])])
            for t, a, b in zip(st["contour_t"], off[:-1], off[1:]):
                self.contours.append((float(t), rz[a:b, 0].copy(), rz[a:b, 1].copy()))
        self._last = {k: v[-1] for k, v in self.history.items()}
        self._handoff = None
        if "handoff_rzphi" in st:
            r, z, phi = np.asarray(st["handoff_rzphi"], dtype=float)
            t_h, r_max = (float(x) for x in st["handoff_t"])
            self._handoff = state_from_nodes(self.case, r, z, phi, t_h, r_max)

    # ------------------------------------------------------------- results
    def summary(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        h = {k: np.asarray(v) for k, v in self.history.items()}
        out: dict[str, tuple[float, str]] = {
            "bem_R_max": (self.R_max, "m"), "bem_t_R_max": (self.t_R_max, "s"),
            "bem_p_gas0": (self.phys.p_gas0, "Pa"), "bem_steps": (float(self.solver.steps), "1"),
            "bem_stop_code": (STOP_CODES[self.stop], "1"),
            "bem_t_jet_formed": (self.t_jet_formed, "s"), "bem_t_jet_concave": (self.t_jet_concave, "s"),
            "bem_t_stop": (self.solver.t, "s"),
            "bem_dt_min": (float(np.min(h["dt"][1:])) if h["dt"].size > 1 else math.nan, "s"),
            "bem_dt_max": (float(np.max(h["dt"][1:])) if h["dt"].size > 1 else math.nan, "s"),
        }
        if self.phys.wall:
            out["bem_min_wall_gap"] = (float(np.min(h["wall_gap"])), "m")
            pw = h["p_wall"][np.isfinite(h["p_wall"])]
            if pw.size:
                out["bem_p_wall_max"] = (float(pw.max()), "Pa")
        jet = h["jet_exists"] > 0
        if jet.any():
            out["bem_jet_tip_velocity_final"] = (float(h["jet_tip_velocity"][-1]), "m/s")
            out["bem_jet_tip_velocity_max"] = (float(np.max(h["jet_tip_velocity"][jet])), "m/s")
            for key, name in (("jet_velocity", "bem_jet_velocity"), ("jet_velocity_rim", "bem_jet_velocity_rim")):
                vm = h[key][np.isfinite(h[key])]
                if vm.size:
                    out[f"{name}_first"] = (float(vm[0]), "m/s")
                    out[f"{name}_max"] = (float(vm.max()), "m/s")
                    out[f"{name}_final"] = (float(vm[-1]), "m/s")
                    out[f"{name}_median"] = (float(np.median(vm)), "m/s")
            out["bem_jet_gap_final"] = (float(h["jet_gap"][-1]), "m")
        if self._handoff is not None:
            out["bem_t_handoff"] = (self._handoff.t, "s")
            out["bem_jet_tip_velocity_handoff"] = (self._handoff.jet_tip_velocity, "m/s")
            out["bem_jet_velocity_handoff"] = (float(self._handoff.jet_velocity), "m/s")
            out["bem_jet_velocity_rim_handoff"] = (float(self._handoff.jet_velocity_rim), "m/s")
        if self.stop == "jet_impact":
            out["bem_t_jet_impact"] = (self.solver.t, "s")
        return out

    def vtk_datasets(self, t: float) -> dict:
        ev = self.solver.current()
        return {"bem_surface": surface_polydata(ev)}

    def plots(self, out_dir, series) -> list:
        return make_plots(self, out_dir)


__all__ = ["BemModule", "STOP_CODES", "HISTORY_KEYS"]
