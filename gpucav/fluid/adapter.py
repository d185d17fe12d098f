"""The fluid module as seen by gpucav.simulation (make_module(case, device))."""
from __future__ import annotations

import logging
import math

import numpy as np

from ..contracts import BlowUp, HandoffState, WallLoad
from ..io.plots import figure, save_figure
from ..parallel import whole_from_pieces
from .boundaries import p_inf
from .events import EventStats, center_index
from .collapse import collapse_minimum, collapse_peaks, volume_varies, wall_center_items
from .handoff import HandoffReport, first_impact_peak, gas_reference_density, handoff_conserved, material_roles
from .options import SIDES, Boundary, Clock, Report, wall_side
from .probes import WallMaps, WallShearMaps, probe_cells
from .jetstats import jet_plots, jet_report, near_wall_radial_velocity, wall_history_row
from .pressure_field import PressureField
from .reports import bubble_comparison, riemann_1d
from .solver import FluidSolver

log = logging.getLogger(__name__)

VOLUME_EVERY = 10  # report 'wall_collapse': gas volume recorded every this many fluid steps [-]


class FluidModule:
    """Adapter around FluidSolver: double-buffered state, wall maps, probes, checks, checkpoints."""

    name = "fluid"

    def __init__(self, case, device, events: bool = True):
        self.case, self.cfg = case, case.fluid
        dev = device.warp if hasattr(device, "warp") else str(device)
        self.solver = FluidSolver(self.cfg, precision=case.precision.value, driving=case.driving, device=dev)
        self.state = self.solver.initial_state()
        self.spare = self.solver.new_state()
        self._eps = float(np.finfo(self.solver.np_real).eps)
        side = wall_side(self.cfg)
        p_ref = self.cfg.probes.impulse_reference
        p_ref = case.driving.p0 if p_ref is None else p_ref
        self.wall = WallMaps(self.solver, side, p_ref, self.cfg.probes.wall_pressure) if side is not None else None
        self.probes = probe_cells(self.solver.grid, self.cfg.probes.points)
        self.gas = [m for m, mc in enumerate(self.cfg.materials) if mc.eos.value == "ideal_gas"]
        self.units = {"fluid_p_max": "Pa", "fluid_gas_volume": "m^3", "fluid_R_eq": "m", "fluid_p_wall_center": "Pa"}
        self.units.update({f"fluid_p_probe{i}": "Pa" for i in range(len(self.probes))})
        self._prim = None
        self.handoff_report = None  # gpucav.fluid.handoff.HandoffReport once started from a BEM state
        self.wall_axis_history: list[tuple[float, float]] = []  # (t [s], p_wall(r=0) [Pa]) every step after it
        # report 'wall_collapse': (t [s], largest wall pressure [Pa], its wall coordinate [m]) every step and
        # (t [s], gas volume [m^3]) every VOLUME_EVERY steps (the output samples may be far apart: fig07's
        # fluid phase is the last 3 us of a 2.5 ms run)
        self.wall_max_history: list[tuple[float, float, float]] = []
        self.gas_volume_history: list[tuple[float, float]] = []
        self._track_wall_max = self.cfg.report == Report.WALL_COLLAPSE and side is not None
        # symmetry planes halve the simulated body: volumes are reported for the whole body
        self.mirror_factor = 2.0 ** sum(1 for s in SIDES[: 2 * self.cfg.dim]
                                        if self.cfg.boundaries.kind(s) == Boundary.SYMMETRY)
        if self.wall is not None:
            self.wall.accumulate(0.0)  # (report 'wall_collapse' records from the first step or the hand-off on)
        self.wall_history: list = []  # report 'jet': (t, wall-shear row, u_r at r = 2 D) at each sample
        self.mean_u, self.mean_count = None, 0  # sum of the sampled velocity fields after probes.average_after
        # and of those in the averaging window's second half (t >= mean_split_time(); the first half is the
        # difference), for the steadiness check of the 'jet' report (gpucav/fluid/jetstats.py);
        # mean_t0: the first averaged sample's time; mean_halves_known: False after a restart that cannot
        # tell the halves apart (a checkpoint from before the split, or a t_end moved after the midpoint)
        self.mean_u2, self.mean_count2, self.mean_t0, self.mean_halves_known = None, 0, math.nan, True
        self.shear = WallShearMaps(self.solver, side) if self.cfg.probes.wall_shear else None
        if self.shear is not None:
            self.shear.accumulate(0.0)
            self.shear_probes = [self.shear.face_index(pt) for pt in self.cfg.probes.points]
            self.units.update({"fluid_tau_wall_max": "Pa"})
            self.units.update({f"fluid_tau_wall_probe{i}": "Pa" for i in range(len(self.shear_probes))})
        # report 'pressure_field' (Fig. 18): p along the line through the bubble centre at every sample
        self.pfield = PressureField(self) if self.cfg.report == Report.PRESSURE_FIELD else None

        # probes.events: impulsive wall events every step and the no-nuclei twin (gpucav/fluid/events.py); the twin
        # is this case's fluid once more, with no events of its own and no coupled module attached to it
        self.events = None
        if self.cfg.probes.events is not None and events:
            self.events = EventStats(self, lambda: FluidModule(case, device, events=False))
            self.units.update(self.events.units())

    # ------------------------------------------------------- BEM hand-off
    def start_from_bem(self, state: HandoffState, t: float) -> None:
        """Replace the fluid state by the BEM hand-off state at time t (see gpucav/fluid/handoff.py).

        Gas: the first ideal-gas material at the BEM bubble pressure, density rho_g0 V0 / V + rho_vapour; liquid:
        the first other material with the BEM field velocity and unsteady-Bernoulli pressure.  The
        wall maps restart at t (peak and impulse cover the compressible phase only).
        """
        gas, liquid = material_roles(self.cfg)
        rho_g0, V0, rho_v = gas_reference_density(state)
        V = 4.0 / 3.0 * math.pi * float(state.R_eq) ** 3
        q, rep = handoff_conserved(self.solver, state, gas=gas, liquid=liquid, rho_gas=rho_g0 * V0 / V + rho_v, t=t)
        self.solver.boundaries.reset_memory()  # the far-field radiation memory restarts with this state
        self.state = self.solver.state_from_interior(q.astype(self.solver.np_real), t)
        self.state.t = t
        self.spare = self.solver.new_state()
        self._prim = None
        self.handoff_report = rep
        log.info("fluid: started from the BEM at t = %.6e s: gas volume %.4e m^3 (BEM %.4e, %+.2f%%), "
                 "%d field points exact, %d interpolated, %.1f s", t, rep.gas_volume, rep.bem_volume,
                 100 * rep.volume_error, rep.exact_points, rep.interpolated_points, rep.seconds)
        if self.wall is not None:
            self.wall = WallMaps(self.solver, self.wall.side, self.wall.p_ref, self.wall.mode)
            self.wall.accumulate(0.0)
            self.wall_axis_history = [(t, float(self.wall.p.numpy().reshape(-1)[0]))]
            self.wall_max_history, self.gas_volume_history = [], []
            if self._track_wall_max:
                self._record_wall_max()

    # ---------------------------------------------------------------- loop
    def max_dt(self, t: float) -> float:
        dt = self.solver.max_dt(self.case.time.cfl)
        return dt if self.events is None else min(dt, self.events.max_dt(t))  # the twin steps with this run

    def clock_ready(self) -> bool:
        """True when the next steps may run on the device clock (gpucav.simulation uses advance_clocked for
        stretches where only the fluid advances): fluid.clock 'device', no per-step host work in this module
        (event statistics, the 'wall_collapse' history, the hand-off's axis history) and nothing in the solver
        that needs the host's dt; wall-pressure and wall-shear maps accumulate on the device clock)."""
        walls_ok = self.wall is None or not (self._track_wall_max or self.handoff_report is not None)
        return (self.cfg.clock == Clock.DEVICE and walls_ok and self.events is None
                and self.solver.clock_blocker() is None)

    def _maps_on_clock(self) -> None:
        """The wall-pressure and wall-shear maps after a device-clock step (inside its CUDA graph)."""
        if self.wall is not None:
            self.wall.accumulate(0.0, clock=True)
        if self.shear is not None:
            self.shear.accumulate(0.0, clock=True)

    def advance_clocked(self, t: float, t_end: float, t_event: float, dt_max: float, tol: float,
                        max_steps: int) -> tuple[int, float | None]:
        """Up to fluid.graph_steps steps from t with eq. 22 dt on the device, clipped to t_end and the next
        output event t_event exactly as the host loop clips (FluidSolver.advance_on_clock); the state check
        runs once at the end.  Returns (steps taken, the dt that was not finite and positive or None)."""
        self.state.t = t
        self.state, self.spare, n, bad_dt = self.solver.advance_on_clock(
            self.state, self.spare, t=t, t_end=t_end, t_event=t_event, dt_max=dt_max, tol=tol,
            cfl=self.case.time.cfl, max_steps=max_steps, graph_steps=self.cfg.graph_steps,
            after_step=self._maps_on_clock if (self.wall or self.shear) else None,
            after_key=(id(self.wall), id(self.shear)))
        self._prim = None
        if self.shear is not None:
            self.shear.add_elapsed(self.solver.last_dts)
        if n:
            bad = self.solver.find_bad_cell(self.state.q)
            if bad is not None:
                raise BlowUp("fluid", self.state.step, self.state.t, f"cell (i, j, k) = {bad}",
                             "non-finite value or negative partial density")
        return n, bad_dt

    def step(self, t: float, dt: float) -> None:
        self.solver.step(self.state, self.spare, dt)
        self.state, self.spare = self.spare, self.state
        self._prim = None
        if self.wall is not None:
            self.wall.accumulate(dt)
            if self.handoff_report is not None:  # every-step axis wall pressure of the linked phase
                self.wall_axis_history.append((self.state.t, float(self.wall.p.numpy().reshape(-1)[0])))
            if self._track_wall_max:
                self._record_wall_max()
        if self.shear is not None:
            self.shear.accumulate(dt)
        if self.state.step % self.cfg.check_every == 0:
            bad = self.solver.find_bad_cell(self.state.q)
            if bad is not None:
                raise BlowUp("fluid", self.state.step, self.state.t, f"cell (i, j, k) = {bad}",
                             "non-finite value or negative partial density")
        if self.events is not None:  # the twin's step and the wall events of both runs
            self.events.step(t, dt)

    def _record_wall_max(self) -> None:
        pw = self.wall.p.numpy().reshape(-1)
        k = int(np.argmax(pw))
        where = float(self.wall.coords[0][k]) if len(self.wall.coords) == 1 else math.nan
        self.wall_max_history.append((self.state.t, float(pw[k]), where))
        if (len(self.wall_max_history) - 1) % VOLUME_EVERY == 0:
            self.gas_volume_history.append((self.state.t, self.gas_volume()))

    def wall_pressure(self) -> WallLoad:
        if self.wall is None:
            raise ValueError("fluid: no wall side (set probes.wall_side or a 'wall' boundary)")
        return self.wall.load(self.state.t, self.cfg.geometry.value)

    def set_wall_velocity(self, v, coords=None) -> None:
        """Normal velocity of the mapped wall (e.g. the coating surface) [m/s], + = towards the fluid.

        None: rigid wall; a scalar; values on the WallLoad coords (the wall cell centres); or, with
        ``coords``, values at those points, interpolated to the centres.  Used as a moving-wall (piston)
        ghost condition until the next call (gpucav.fluid.boundaries.Boundaries.set_wall_velocity).
        """
        if self.wall is None:
            return
        self.solver.boundaries.set_wall_velocity(self.wall.side, v, coords)

    # ------------------------------------------------------------- outputs
    def primitives(self) -> dict[str, np.ndarray]:
        if self._prim is None:
            self._prim = self.solver.primitives_numpy()
        return self._prim

    def gas_volume(self) -> float:
        """Volume of the gas materials [m^3] (axisymmetric: 2 pi r dr dz; 1D/2D: per unit area/length),
        mirrored across symmetry sides (x2 each)."""
        if not self.gas:
            return 0.0
        pr = self.primitives()
        vol = self.solver.grid.cell_volumes()
        if self.cfg.geometry.value == "2d_axisymmetric":
            vol = vol * 2.0 * math.pi
        vol = vol * self.mirror_factor
        return float(sum((pr["alpha"][m] * vol).sum() for m in self.gas))

    def equivalent_radius(self) -> float:
        v = self.gas_volume()
        geo = self.cfg.geometry.value
        if geo in ("2d_axisymmetric", "3d"):
            return (3.0 * v / (4.0 * math.pi)) ** (1.0 / 3.0)
        return v

    def sample(self, t: float) -> dict[str, float]:
        pr = self.primitives()
        after = self.cfg.probes.average_after
        if after is not None and t >= after:  # report 'jet': mean velocity over the samples after average_after
            if self.mean_count == 0:
                self.mean_t0 = float(t)
            self.mean_u = pr["u"].copy() if self.mean_u is None else self.mean_u + pr["u"]
            self.mean_count += 1
            if self.mean_halves_known and t >= self.mean_split_time():  # the window's second half
                self.mean_u2 = pr["u"].copy() if self.mean_u2 is None else self.mean_u2 + pr["u"]
                self.mean_count2 += 1
        if self.cfg.report.value == "jet" and self.shear is not None:  # fig. 10: tau_w(r, t) and u_r near the wall
            self.wall_history.append((t, wall_history_row(self), near_wall_radial_velocity(self)))
        if self.pfield is not None:
            self.pfield.sample(t, pr)
        out = {"fluid_p_max": float(pr["p"].max()), "fluid_gas_volume": self.gas_volume(),
               "fluid_R_eq": self.equivalent_radius()}
        if self.events is not None:
            out.update(self.events.sample(t))
        for i, (k, j, ii) in enumerate(self.probes):
            out[f"fluid_p_probe{i}"] = float(pr["p"][k, j, ii])
        if self.wall is not None:
            # the wall face nearest to 0 on every transverse axis: the axis cell in r-z, the middle of a full 3D or
            # planar wall (element [0] there was a corner: wrong fig13 3D centre traces before 2026-12-25)
            out["fluid_p_wall_center"] = float(self.wall.p.numpy()[center_index(self.wall, ())])
        if self.shear is not None:
            tau_abs = self.shear.abs.numpy()
            out["fluid_tau_wall_max"] = float(tau_abs.max())
            tau0 = self.shear.tau[0].numpy() if self.cfg.dim == 2 else tau_abs  # 2D: signed, 3D: |tau|
            for i, (a, b) in enumerate(self.shear_probes):
                out[f"fluid_tau_wall_probe{i}"] = float(tau0[a, b])
        return out

    def mean_split_time(self) -> float:
        """The midpoint of the averaging window [first averaged sample, time.t_end] [s] (NaN before the first
        one): samples at or after it form the second half.  The first sample rather than probes.average_after,
        so that a run started by --init-from after average_after splits the window it really averages."""
        return 0.5 * (self.mean_t0 + float(self.case.time.t_end))

    def summary(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        """The fluid's summary items.  The bubble's collapse keys all refer to the part of the run after the gas
        volume's peak (a bubble that first grows -- Fig. 18's release, a pressure drop, the particle cases --
        starts with its initial state and the release wave, which are no collapse):

        * ``t_min_volume`` / ``R_eq_min``: the smallest gas volume at or after the volume's peak (a collapse
          from the start: the run's minimum); absent while the bubble has not collapsed, i.e. after its peak
          the volume never fell by collapse.COLLAPSE_DROP_FRACTION (5 %) of the run's volume range below the peak (still
          growing at the end, a plateau, one noisy last sample), or when the volume is constant to round-off;
          report 'wall_collapse' takes them from its finer volume history (every VOLUME_EVERY fluid steps);
        * ``t_peak_wall_center`` / ``peak_wall_center_pressure``: the largest sampled wall-centre pressure at or
          after the volume's peak (over the whole run without gas or with a volume constant to round-off);
          ``t_jet_impact``: the first wall-centre local maximum there above 2 |p_inf| and a quarter of that
          peak; ``wall_center_peak_count``: how many such maxima; all four absent while the bubble has not
          collapsed (wall_center_items); ``peak_wall_pressure`` stays the largest wall pressure of the whole run;
        * ``t_min_volume_over_bubble_t_min``: the t_min_volume above over the spherical model's first collapse
          minimum (gpucav.fluid.reports.bubble_comparison; absent without either)."""
        out: dict[str, tuple[float, str]] = {}
        for name, value in self.solver.counter_values().items():
            out[f"fluid_{name}_count"] = (float(value), "1")
        if self.events is not None:  # impulsive wall events of this run and its no-nuclei twin
            out.update(self.events.summary(series))
        if "fluid_p_max" in series and np.isfinite(series["fluid_p_max"]).any():  # NaN before a hand-off
            out["fluid_p_max"] = (float(np.nanmax(series["fluid_p_max"])), "Pa")
        if self.wall is not None:
            peak = self.wall.maps()["peak"]
            out["peak_wall_pressure"] = (float(np.max(peak)), "Pa")
            if "fluid_p_wall_center" in series:  # the collapse's wall-centre load (wall_center_items)
                vol = series["fluid_gas_volume"] if self.gas and "fluid_gas_volume" in series else None
                out.update(wall_center_items(series["t"], series["fluid_p_wall_center"], vol,
                                             p_inf(self.case.driving, 0.0), self._eps))
        if self.gas and "fluid_gas_volume" in series and volume_varies(series["fluid_gas_volume"], self._eps):
            # the smallest volume after the volume peak (a bubble that first grows: its collapse, not t = 0);
            # none while the bubble has not collapsed (collapse_minimum: fell < 5 % of its range after the peak)
            k = collapse_minimum(series["fluid_gas_volume"])
            if k is not None:
                out["t_min_volume"] = (float(series["t"][k]), "s")
                out["R_eq_min"] = (float(series["fluid_R_eq"][k]), "m")
        out["fluid_p_inf_end"] = (p_inf(self.case.driving, self.state.t), "Pa")
        if self.handoff_report is not None:
            rep = self.handoff_report
            out["t_handoff"] = (rep.t, "s")
            out["handoff_gas_volume_error"] = (rep.volume_error, "1")
            out["handoff_bem_jet_tip_velocity"] = (rep.jet_tip_velocity, "m/s")
            if len(self.wall_axis_history) > 1:
                th, ph = np.asarray(self.wall_axis_history).T
                k = int(np.argmax(ph))
                out["peak_wall_axis_pressure"] = (float(ph[k]), "Pa")  # every fluid step, first cell off the axis
                out["t_peak_wall_axis"] = (float(th[k]), "s")
                out["t_peak_after_handoff"] = (float(th[k] - rep.t), "s")
                p_imp, t_imp = first_impact_peak(th, ph)
                out["impact_peak_wall_axis_pressure"] = (p_imp, "Pa")  # first local max >= half the peak
                out["t_impact_peak_after_handoff"] = (t_imp - rep.t, "s")
        if self.shear is not None:
            m = self.shear.maps()
            k = int(np.argmax(m["peak"]))
            out["peak_wall_shear"] = (float(m["peak"].reshape(-1)[k]), "Pa")
            if len(self.shear.coords) == 1:
                out["r_peak_wall_shear"] = (float(self.shear.coords[0][k]), "m")  # where the peak map is largest
            out["rms_wall_shear_max"] = (float(np.max(m["rms"])), "Pa")
            out["wall_shear_final_max"] = (float(np.max(m["abs"])), "Pa")
        if self.cfg.report.value == "riemann_1d":
            out.update(riemann_1d(self))
        if self.cfg.report.value == "jet":
            out.update(jet_report(self))
        if self.cfg.report.value == "cleaning" and self.wall is not None:
            out.update(self._cleaning_summary())
        if self.pfield is not None:
            out.update(self.pfield.summary(series))
        if self._track_wall_max:  # NaN items until the run has a jet and a volume minimum
            th, pm, rm = np.asarray(self.wall_max_history, dtype=float).reshape(-1, 3).T
            tv, vv = np.asarray(self.gas_volume_history, dtype=float).reshape(-1, 2).T
            out.update(collapse_peaks(th, pm, rm, tv, vv))
            # the minimum from every 10th step, not from the (sparse) samples; after the volume peak, as above
            k = collapse_minimum(vv) if volume_varies(vv, self._eps) else None
            if k is not None:
                out["t_min_volume"] = (float(tv[k]), "s")
                v = float(vv[k])  # as equivalent_radius(): a sphere's radius in r-z / 3D, the area per length in 2D
                rz3 = self.cfg.geometry.value in ("2d_axisymmetric", "3d")
                out["R_eq_min"] = ((3.0 * v / (4.0 * math.pi)) ** (1.0 / 3.0) if rz3 else v, "m")
        if self.gas and self.cfg.dim > 1 and "R" in series and "fluid_R_eq" in series and self.case.bubble is not None:
            # last: the t_min_volume reported (report 'wall_collapse' replaces the sampled one with its finer one)
            out.update(bubble_comparison(series, self.case.bubble.R0, out.get("t_min_volume", (math.nan,))[0]))
        return out

    def _cleaning_summary(self) -> dict[str, tuple[float, str]]:
        """report 'cleaning': the peak of the wall impulse map int (p - p_ref) dt and where the peak
        pressure and impulse sit on the wall (2D: the wall coordinate; 3D: distance from the origin)."""
        maps = self.wall.maps()
        out: dict[str, tuple[float, str]] = {}
        for key, name in (("impulse", "peak_wall_impulse"), ("peak", "peak_wall_pressure")):
            m = np.asarray(maps[key])
            k = int(np.argmax(m))
            if key == "impulse":
                out[name] = (float(m.reshape(-1)[k]), "Pa s")
            if len(self.wall.coords) == 1:
                where = abs(float(self.wall.coords[0][k]))
            else:  # (n_t1, n_t0) storage: row index is the second transverse axis
                i1, i0 = np.unravel_index(k, m.shape)
                where = math.hypot(float(self.wall.coords[0][i0]), float(self.wall.coords[1][i1]))
            out[f"r_{name}"] = (where, "m")
        return out

    # --------------------------------------------------------- checkpoints
    def state_dict(self) -> dict[str, np.ndarray]:
        d = {"q": self.state.q.numpy().copy(), "t": np.array(self.state.t), "step": np.array(self.state.step),
             "counters": self.solver.counters.numpy().copy()}
        if self.events is not None:
            d.update(self.events.state_dict())
        d.update(self.solver.boundaries.memory_state())
        if self.handoff_report is not None:  # so a restart after the hand-off keeps its summary items
            r = self.handoff_report
            d["handoff"] = np.array([r.t, r.bem_volume, r.gas_volume, r.p_bubble, r.rho_gas, r.jet_tip_velocity,
                                     r.exact_points, r.interpolated_points, r.seconds])
            d["wall_axis_history"] = np.asarray(self.wall_axis_history, dtype=np.float64).reshape(-1, 2)
        if self.shear is not None:
            d.update(self.shear.state_dict())
        if self.wall_max_history:
            d["wall_max_history"] = np.asarray(self.wall_max_history, dtype=np.float64).reshape(-1, 3)
            d["gas_volume_history"] = np.asarray(self.gas_volume_history, dtype=np.float64).reshape(-1, 2)
        if self.mean_u is not None:
            d["mean_u_sum"], d["mean_u_count"] = self.mean_u.copy(), np.array(self.mean_count)
            d["mean_u_t0"], d["mean_u_split"] = np.array(self.mean_t0), np.array(self.mean_split_time())
            d["mean_u_halves_known"] = np.array(int(self.mean_halves_known))
            d["mean_u_half2_count"] = np.array(self.mean_count2)
            if self.mean_u2 is not None:
                d["mean_u_half2_sum"] = self.mean_u2.copy()
        if self.pfield is not None:
            d.update(self.pfield.state_dict())
        if self.wall_history:
            d["jet_history_t"] = np.array([h[0] for h in self.wall_history])
            d["jet_history_tau"] = np.array([h[1] for h in self.wall_history])
            d["jet_history_ur"] = np.array([h[2] for h in self.wall_history])
        if self.wall is not None:
            d.update({f"wall_{k}": v.copy() for k, v in
                      (("peak", self.wall.peak.numpy()), ("impulse", self.wall.impulse.numpy()), ("p", self.wall.p.numpy()))})
        return d

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        if "block_pieces" in d:  # written by several MPI ranks: join the pieces (gpucav.parallel)
            d = dict(d, q=whole_from_pieces(self.solver.grid, d["block_pieces"], self.solver.np_real))
        self.state.q.assign(d["q"].astype(self.solver.np_real))
        self.state.t, self.state.step = float(d["t"]), int(d["step"])
        self.solver.counters.assign(d["counters"])
        self.solver.boundaries.load_memory(d)
        if self.events is not None:
            self.events.load_state_dict(d)
        if self.wall is not None:
            self.wall.peak.assign(d["wall_peak"])
            self.wall.impulse.assign(d["wall_impulse"])
            self.wall.p.assign(d["wall_p"])
        self.solver.update_primitives(self.state.q, self.state.t)
        self._prim = None
        if self.shear is not None:
            self.shear.load_state_dict(d)
        if "jet_history_t" in d:
            self.wall_history = [(float(t), np.asarray(r), float(u)) for t, r, u in
                                 zip(d["jet_history_t"], d["jet_history_tau"], d["jet_history_ur"])]
        if "wall_max_history" in d:
            self.wall_max_history = [tuple(x) for x in np.asarray(d["wall_max_history"]).tolist()]
            self.gas_volume_history = [tuple(x) for x in np.asarray(d["gas_volume_history"]).tolist()]
        if "mean_u_sum" in d:
            self.mean_u, self.mean_count = np.asarray(d["mean_u_sum"]).copy(), int(d["mean_u_count"])
            self._load_mean_halves(d)
        if self.pfield is not None:
            self.pfield.load_state_dict(d)
        if "handoff" in d:
            h = np.asarray(d["handoff"], dtype=float)
            self.handoff_report = HandoffReport(*h[:6], int(h[6]), int(h[7]), float(h[8]))
            self.wall_axis_history = [tuple(x) for x in np.asarray(d["wall_axis_history"]).tolist()]

    def _load_mean_halves(self, d: dict[str, np.ndarray]) -> None:
        """The second-half sum of a checkpoint, where it still splits this run's window: the halves stay known
        when the checkpoint's split time is this run's (same t_end) or when no sample so far can lie in the second
        half (checkpoint time before this run's split: every averaged sample is in the first).  A checkpoint
        written before the split existed (no mean_u_t0) or one whose second half began under another t_end:
        unknown, and the 'jet' summary says so (jet_mean_halves_known = 0)."""
        self.mean_u2, self.mean_count2 = None, 0
        if "mean_u_t0" not in d:
            self.mean_t0, self.mean_halves_known = math.nan, False
            log.warning("fluid: the checkpoint's mean velocity has no half-window split (written before it "
                        "existed): the jet summary's steadiness check reports the halves as unknown")
            return
        self.mean_t0 = float(d["mean_u_t0"])
        if not bool(d["mean_u_halves_known"]):  # unknown already in the run that wrote it
            self.mean_halves_known = False
            return
        split, saved = self.mean_split_time(), float(d["mean_u_split"])
        if math.isclose(split, saved, rel_tol=1e-12, abs_tol=0.0):
            self.mean_count2 = int(d["mean_u_half2_count"])
            if "mean_u_half2_sum" in d:
                self.mean_u2 = np.asarray(d["mean_u_half2_sum"]).copy()
        elif not self.state.t < split:
            self.mean_halves_known = False
            log.warning("fluid: time.t_end moved the mean velocity's half-window split from %.6e s to %.6e s, "
                        "before the checkpoint's t = %.6e s: the jet summary reports the halves as unknown",
                        saved, split, self.state.t)

    def plots(self, out_dir, series: dict[str, np.ndarray]) -> list:
        """Equivalent radius (with the spherical-bubble R if present), probe and wall-axis pressures vs time,
        and the final wall peak-pressure / impulse maps."""
        out = []
        t = series.get("t")
        if t is None or len(t) < 2:
            return out
        if self.events is not None:  # Fig. 13, the wall-event maps of both runs, the nuclei snapshots
            out += self.events.plots(out_dir)
        # (a linked run that ends before its BEM hand-off has no fluid samples: only the plots of what it has)
        if self.gas and self.cfg.dim > 1 and "fluid_R_eq" in series:
            fig, ax = figure()
            ax.plot(t * 1e6, series["fluid_R_eq"] * 1e6, label="fluid: equivalent radius")
            if "R" in series:
                ax.plot(t * 1e6, series["R"] * 1e6, "--", label="spherical bubble model")
            ax.set_xlabel("t [us]"), ax.set_ylabel("R [um]"), ax.legend()
            out.append(save_figure(fig, out_dir / "fluid_radius.png"))
        keys = [k for k in series if k.startswith("fluid_p_probe")] + (["fluid_p_wall_center"] if self.wall
                                                                       and "fluid_p_wall_center" in series else [])
        if keys:
            fig, ax = figure()
            for k in keys:
                ax.plot(t * 1e6, series[k] / 1e6, label=k.replace("fluid_", ""))
            ax.set_xlabel("t [us]"), ax.set_ylabel("p [MPa]"), ax.legend()
            out.append(save_figure(fig, out_dir / "fluid_pressures.png"))
        if self.cfg.dim == 2:  # final pressure profile along the first grid row (z = z_lo: the symmetry plane / wall)
            pr = self.primitives()
            fig, ax = figure()
            ax.plot(self.solver.grid.centers(0) * 1e6, pr["p"][0, 0] / 1e6)
            ax.set_xlabel("r or x [um] (first row)"), ax.set_ylabel(f"p [MPa] at t = {self.state.t:.3e} s")
            out.append(save_figure(fig, out_dir / "fluid_pressure_profile.png"))
        if len(self.wall_axis_history) > 1:  # linked run: every fluid step after the BEM hand-off
            th, ph = np.asarray(self.wall_axis_history).T
            fig, ax = figure()
            ax.plot((th - th[0]) * 1e9, ph / 1e6)
            ax.set_xlabel(f"t - t_handoff [ns] (t_handoff = {th[0] * 1e6:.4f} us)")
            ax.set_ylabel("wall pressure on the axis [MPa]")
            out.append(save_figure(fig, out_dir / "fluid_wall_axis_pressure.png"))
        if self.cfg.report.value == "jet":
            out += jet_plots(self, out_dir, series)
        if self.pfield is not None:
            out += self.pfield.plot(out_dir, series)
        if self._track_wall_max and len(self.wall_max_history) > 2:
            out.append(self._collapse_plot(out_dir, series))
        if self.wall is not None and len(self.wall.coords) == 1:
            maps = self.wall.maps()
            fig, ax = figure()
            ax.plot(self.wall.coords[0] * 1e3, maps["peak"] / 1e6, label="peak pressure [MPa]")
            ax.plot(self.wall.coords[0] * 1e3, maps["impulse"], label="impulse int(p - p_ref) dt [Pa s]")
            ax.set_xlabel("wall coordinate [mm]"), ax.legend()
            out.append(save_figure(fig, out_dir / "fluid_wall_maps.png"))
        return out

    def _collapse_plot(self, out_dir, series):
        """report 'wall_collapse' (paper Fig. 7): equivalent radius and the largest wall pressure vs time,
        peaks marked."""
        th, pm, rm = np.asarray(self.wall_max_history).T
        tv, vv = np.asarray(self.gas_volume_history).reshape(-1, 2).T
        s = collapse_peaks(th, pm, rm, tv, vv)
        fig, ax = figure()
        ax.plot(th * 1e6, pm / 1e6, lw=1, label="largest wall pressure")
        for key, tkey, mk in (("peak_wall_pressure_jet", "t_peak_jet", "v"),
                              ("peak_wall_pressure_ring", "t_peak_ring", "^")):
            if math.isfinite(s[key][0]):
                ax.plot(s[tkey][0] * 1e6, s[key][0] / 1e6, mk, ms=8,
                        label=f"{key.split('_')[-1]} peak {s[key][0] / 1e6:.0f} MPa at {s[tkey][0] * 1e6:.4f} us")
        ax.set_xlabel("t [us]"), ax.set_ylabel("wall pressure [MPa]")
        ax2 = ax.twinx()
        ax2.plot(tv * 1e6, (3.0 * vv / (4.0 * math.pi)) ** (1.0 / 3.0) * 1e3, "k--", lw=1, label="R_eq (gas)")
        ax2.set_ylabel("equivalent radius [mm]")
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper right")
        return save_figure(fig, out_dir / "fluid_wall_collapse.png")

    def vtk_datasets(self, t: float) -> dict:
        import pyvista as pv  # optional heavy dependency: only for VTK output

        g = self.solver.grid
        f = [g.faces[a] if a < g.dim else np.array([0.0, 0.0 + g.min_spacing()]) for a in range(3)]
        grid = pv.RectilinearGrid(f[0], f[1], f[2])
        pr = self.primitives()
        names = [m.name for m in self.cfg.materials]
        grid.cell_data["p"] = pr["p"].ravel()
        grid.cell_data["rho"] = pr["rho_mix"].ravel()
        for m, n in enumerate(names):
            grid.cell_data[f"alpha_{n}"] = pr["alpha"][m].ravel()
        for d in range(g.dim):
            grid.cell_data[f"u{'xyz'[d]}"] = pr["u"][d].ravel()
        out = {"fluid": grid}
        if self.events is not None and self.events.twin is not None:  # the no-nuclei twin's fields
            out["fluid_baseline"] = self.events.twin.vtk_datasets(t)["fluid"]
        if g.dim > 1:
            ux, uy = pr["u"][0], pr["u"][1]
            x, y = g.centers(0), g.centers(1)
            # vorticity about the third axis (2D / r-z: omega_theta = du_r/dz - du_z/dr; 3D: the z component)
            grid.cell_data["vorticity_z"] = (np.gradient(uy, x, axis=2) - np.gradient(ux, y, axis=1)).ravel()
        if self.shear is not None:
            out["fluid_wall"] = self._wall_dataset(pv)
        return out

    def _wall_dataset(self, pv):
        """The mapped wall face as a one-cell-thick grid: pressure, peak, impulse and the wall-shear maps."""
        g = self.solver.grid
        ax, hi = self.shear.axis, self.shear.hi
        f = [g.faces[a] if a < g.dim else np.array([0.0, g.min_spacing()]) for a in range(3)]
        x0 = g.faces[ax][-1 if hi else 0]
        f[ax] = np.array([x0, x0 + (1 if hi else -1) * 1e-3 * g.min_spacing()])
        f[ax].sort()
        grid = pv.RectilinearGrid(*f)
        maps = {f"tau_wall_{k}": v for k, v in self.shear.maps().items()}
        if self.wall is not None:
            maps.update({f"wall_{k}": v for k, v in self.wall.maps().items()})
        for k, v in maps.items():
            grid.cell_data[k] = np.asarray(v, dtype=np.float64).ravel()
        return grid


def make_module(case, device) -> FluidModule:
    return FluidModule(case, device)
