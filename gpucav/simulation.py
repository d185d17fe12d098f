"""The one coupling loop.

Each physics module that a Case switches on is wrapped in a small adapter that
satisfies :class:`Module`.  ``Simulation.advance`` runs them in physical order:

    dt = min(module dt limits, time to the next output event)
    fluid step -> nuclei sample_fluid/step/deposit -> particles -> coating (sub-cycled,
    with the fluid's new wall pressures) -> stand-alone solvers (bubble ODE, BEM)
    -> t += dt -> samples / VTK / checkpoints

The loop itself never branches on strings; coupling is explicit method calls.
"""
from __future__ import annotations

import logging
import math
import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .bem.adapter import make_module as make_bem
from .bubble.adapter import make_module as make_bubble
from .coating.adapter import make_module as make_coating
from .config import Case
from . import parallel
from .contracts import BlowUp, Module, WallLimit
from .schema import ConfigError
from .exchange import HostExchange, make_exchange
from .fluid.distributed import make_module as make_fluid
from .particles.adapter import make_module as make_particles
from .nuclei.distributed import make_module as make_nuclei

log = logging.getLogger(__name__)


@dataclass
class Events:
    """Output schedule: counts of evenly spaced events over [0, t_end]."""

    t_end: float
    samples: int
    vtk_frames: int
    checkpoints: int
    next_sample: int = 0
    next_vtk: int = 0
    next_checkpoint: int = 1

    def time_of(self, kind: str, k: int) -> float:
        """Time of the k-th event: samples and VTK frames include t = 0 and t_end, checkpoints neither."""
        if kind == "sample":
            return self.t_end * k / max(self.samples - 1, 1)
        if kind == "vtk":
            return self.t_end * k / max(self.vtk_frames - 1, 1)
        return self.t_end * k / (self.checkpoints + 1)

    def next_time(self) -> float:
        ts = []
        if self.next_sample < self.samples:
            ts.append(self.time_of("sample", self.next_sample))
        if self.next_vtk < self.vtk_frames:
            ts.append(self.time_of("vtk", self.next_vtk))
        if self.next_checkpoint <= self.checkpoints:
            ts.append(self.time_of("checkpoint", self.next_checkpoint))
        return min(ts) if ts else self.t_end

    def resume_after(self, t: float, tol: float) -> list[str]:
        """Point every counter at its first event later than ``t`` + ``tol`` (a restart at time ``t``: every
        event up to it belongs to the run that wrote the checkpoint).  With the checkpoint's own schedule the
        counters do not move (a periodic checkpoint is written after its own counter moved on; one from before
        that change, whose counter still points at itself, is not written again at ``t`` either); after a change of ``t_end`` (a restart-free field) the events are spaced anew and
        the ones the new schedule puts before ``t`` are skipped, not fired together at ``t``.  VTK frames and
        checkpoints are files named by their index (a restart into the same folder continues the numbering), so
        their counters only move forward: after a longer ``t_end`` they keep their next index, whose time under
        the new schedule may leave a gap after ``t``, rather than overwrite the earlier frames and checkpoints
        (review-s9).  Returns the kinds whose counter moved."""
        moved = []
        for kind, attr, first, last in (("sample", "next_sample", 0, self.samples - 1),
                                        ("vtk", "next_vtk", 0, self.vtk_frames - 1),
                                        ("checkpoint", "next_checkpoint", 1, self.checkpoints)):
            k = first
            while k <= last and self.time_of(kind, k) <= t + tol:
                k += 1
            if kind != "sample":
                k = max(k, getattr(self, attr))
            if k != getattr(self, attr):
                moved.append(kind)
                setattr(self, attr, k)
        return moved


@dataclass
class Simulation:
    """Runs the modules of one Case from t = 0 (or a checkpoint) to t_end.

    ``fluid`` owns the grid that the coupled modules talk to; ``nuclei``,
    ``particles`` and ``coating`` couple to it; everything else in ``modules``
    (spherical bubble, BEM) steps on its own.  With ``handoff`` set, the fluid
    sleeps until the BEM bubble reports its jet is about to hit, then starts from
    the BEM state and the BEM module stops (the paper's incompressible to
    compressible link).
    """

    case: Case
    modules: list[Module]
    fluid: Any | None = None
    nuclei: Any | None = None
    particles: Any | None = None
    coating: Any | None = None
    bem: Any | None = None
    handoff: bool = False
    t: float = 0.0
    step_count: int = 0
    handoff_time: float = math.nan
    series: dict[str, list[float]] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    on_vtk: Callable[["Simulation", int], None] | None = None
    on_checkpoint: Callable[["Simulation", int], None] | None = None
    on_progress: Callable[[float], None] | None = None
    wall_limit: float | None = None  # seconds of wall clock for advance(); past it: WallLimit between steps
    events: Events | None = None
    exchange: Any = field(default_factory=HostExchange)  # fluid <-> coating wall exchange (gpucav/exchange.py)

    def __post_init__(self) -> None:
        o = self.case.output
        self.events = Events(self.case.time.t_end, o.samples, o.vtk_frames, o.checkpoints)
        for m in self.modules:
            self.units.update(getattr(m, "units", {}))
        self.units.setdefault("t", "s")

    def active(self) -> list[Any]:
        """Modules that advance now (the fluid waits for the hand-off; BEM stops after it)."""
        handed = not math.isnan(self.handoff_time)
        return [m for m in self.modules
                if not (self.handoff and ((m is self.fluid and not handed) or (m is self.bem and handed)))]

    # ------------------------------------------------------------------ loop
    def advance(self, t_end: float | None = None) -> None:
        t_end = self.case.time.t_end if t_end is None else t_end
        tol = 1e-12 * max(t_end, 1e-30)
        deadline = None if self.wall_limit is None else time.monotonic() + self.wall_limit
        self._fire_events(tol)
        while self.t < t_end - tol:
            if deadline is not None and self._past(deadline):
                raise WallLimit(self.step_count, self.t, self.wall_limit)
            if self.step_count >= self.case.time.max_steps:
                raise BlowUp("simulation", self.step_count, self.t, "-", "max_steps reached")
            live = self.active()
            if self._advance_fluid_on_device(live, t_end, tol):
                continue
            dt = min([self.case.time.dt_max, t_end - self.t, self.events.next_time() - self.t]
                     + [m.max_dt(self.t) for m in live])
            if not (dt > 0 and math.isfinite(dt)):
                raise BlowUp("simulation", self.step_count, self.t, "-", f"time step {dt!r}")
            self._step(live, dt)
            self.t += dt
            self.step_count += 1
            if self.handoff and math.isnan(self.handoff_time) and self.bem.handoff_ready():
                self.fluid.start_from_bem(self.bem.handoff_state(), self.t)
                self.handoff_time = self.t
            if self.on_progress is not None:
                self.on_progress(self.t)
            self._fire_events(tol)

    def _past(self, deadline: float) -> bool:
        """Whether the wall clock passed ``deadline``; under MPI rank 0 decides for every rank (one broadcast)."""
        late = time.monotonic() > deadline
        comm = parallel.world()
        return bool(comm.bcast(late, root=0)) if comm is not None else late

    def _advance_fluid_on_device(self, live: list[Any], t_end: float, tol: float) -> bool:
        """When the fluid keeps dt on the device (fluid.clock, FluidModule.clock_ready) and every other live
        module only replays dt (``replays_fluid_dt``: the spherical-bubble ODE): up to fluid.graph_steps steps
        with the same dt and stop rule as this loop's, one host sync, then the others step through the same
        (t, dt) sequence; False: step here."""
        f = self.fluid
        others = [m for m in live if m is not f]
        if f is None or f not in live or not f.clock_ready() or \
                not all(getattr(m, "replays_fluid_dt", False) for m in others):
            return False
        tc = self.case.time
        n, bad_dt = f.advance_clocked(self.t, t_end, self.events.next_time(), tc.dt_max, tol,
                                      tc.max_steps - self.step_count)
        if n:
            t = self.t
            for dt in f.solver.last_dts:  # the host loop's t += dt, in the same float64 order
                for m in others:
                    m.step(t, dt)
                t += dt
            self.t = t
            self.step_count += n
            if self.on_progress is not None:
                self.on_progress(self.t)
            self._fire_events(tol)
        if bad_dt is not None:
            raise BlowUp("simulation", self.step_count, self.t, "-", f"time step {bad_dt!r}")
        return n > 0

    def _step(self, live: list[Any], dt: float) -> None:
        """One coupled step in physical order."""
        t = self.t
        fluid = self.fluid if self.fluid in live else None
        if fluid is not None:
            fluid.step(t, dt)
        if self.nuclei is not None and fluid is not None:
            self.nuclei.sample_fluid(fluid)
            self.nuclei.step(t, dt)
            self.nuclei.deposit(fluid)
        if self.particles is not None:
            self.particles.step(t, dt)
        if self.coating is not None and (fluid is not None or not self.handoff):
            # (a coating on the fluid's wall waits with the fluid for the BEM hand-off: no load before it)
            if fluid is not None:  # wall pressure -> coating traction (host or device path)
                self.exchange.to_coating(fluid, self.coating)
            self.coating.step(t, dt)  # sub-cycles internally at its own wave-speed CFL
            if fluid is not None:  # coating surface velocity -> moving fluid wall (two-way)
                self.exchange.to_fluid(self.coating, fluid, t + dt)
        for m in live:
            if m is not self.fluid and m is not self.coating and m is not self.nuclei and m is not self.particles:
                m.step(t, dt)

    def _fire_events(self, tol: float) -> None:
        ev = self.events
        while ev.next_sample < ev.samples and ev.time_of("sample", ev.next_sample) <= self.t + tol:
            self._record()
            ev.next_sample += 1
        while ev.next_vtk < ev.vtk_frames and ev.time_of("vtk", ev.next_vtk) <= self.t + tol:
            if self.on_vtk is not None:
                self.on_vtk(self, ev.next_vtk)
            ev.next_vtk += 1
        while ev.next_checkpoint <= ev.checkpoints and ev.time_of("checkpoint", ev.next_checkpoint) <= self.t + tol:
            # the counter moves on before the file is written, so that checkpoint k's own state says that k
            # exists: a restart from it with another t_end never writes index k again, over its own source
            ev.next_checkpoint += 1
            if self.on_checkpoint is not None:
                self.on_checkpoint(self, ev.next_checkpoint - 1)

    def _record(self) -> None:
        if self.coating is not None and self.fluid is not None:
            self.exchange = self.exchange.before_sample(self.fluid, self.coating)
        row = {"t": self.t}
        for m in self.active():
            row.update(m.sample(self.t))
        n = len(self.series.get("t", []))
        for k in set(self.series) | set(row):  # keep every series aligned with 't' (NaN while absent)
            self.series.setdefault(k, [math.nan] * n).append(float(row.get(k, math.nan)))

    # ------------------------------------------------------------ results
    def series_arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(v) for k, v in self.series.items()}

    def summary(self) -> dict[str, tuple[float, str]]:
        arrays = self.series_arrays()
        out: dict[str, tuple[float, str]] = {}
        for m in self.modules:
            out.update(m.summary(arrays))
        out.setdefault("steps", (float(self.step_count), "1"))
        return out

    # ------------------------------------------------------- checkpoints
    def state_dict(self) -> dict[str, np.ndarray]:
        ev = self.events
        state = {
            "sim/t": np.array(self.t), "sim/step": np.array(self.step_count),
            "sim/events": np.array([ev.next_sample, ev.next_vtk, ev.next_checkpoint]),
            "sim/handoff_time": np.array(self.handoff_time),
        }
        for k, v in self.series.items():
            state[f"series/{k}"] = np.asarray(v, dtype=np.float64)
        for m in self.modules:
            for k, v in m.state_dict().items():
                state[f"{m.name}/{k}"] = np.asarray(v)
        return state

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        self.t = float(state["sim/t"])
        self.step_count = int(state["sim/step"])
        self.handoff_time = float(state.get("sim/handoff_time", math.nan))
        self.events.next_sample, self.events.next_vtk, self.events.next_checkpoint = (
            int(x) for x in state["sim/events"])
        moved = self.events.resume_after(self.t, 1e-12 * max(self.case.time.t_end, 1e-30))
        if moved:  # a changed t_end (or a periodic checkpoint written before a23cf97, whose counter pointed at itself)
            log.info("restart at t = %.6e s: %s counters moved to the schedule's first events after it (no burst "
                     "of events at the restart time)", self.t, ", ".join(moved))
        self.series = {k[len("series/"):]: list(np.asarray(v).tolist()) for k, v in state.items()
                       if k.startswith("series/")}
        for m in self.modules:
            prefix = f"{m.name}/"
            m.load_state_dict({k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)})


def build_simulation(case: Case, device: Any, exchange: str | None = None) -> Simulation:
    """Create the adapters for every module the case switches on.

    ``exchange``: how the fluid's wall pressure reaches the coating and its surface velocity comes back
    ('host', 'device' or 'auto' = device on CUDA; gpucav/exchange.py); None reads ``GPUCAV_EXCHANGE``
    (default 'auto')."""
    if parallel.size() > 1:
        unsupported = [name for name in ("particles", "coating", "bem") if getattr(case, name) is not None]
        if unsupported:
            raise ConfigError(f"parallel: {', '.join(unsupported)} not supported on several MPI ranks yet "
                             f"(the fluid, the nuclei and the spherical bubble are); run this case on one rank")
    modules: list[Module] = []
    fluid = coating = bem = nuclei = None
    if case.fluid is not None:
        fluid = make_fluid(case, device)
        modules.append(fluid)
    if case.nuclei is not None:
        nuclei = make_nuclei(case, device)
        if fluid is not None:
            nuclei.couple(fluid)  # source hook in place before the first step (a restart's first step needs it)
        modules.append(nuclei)
    if case.bem is not None:
        bem = make_bem(case, device)
        modules.append(bem)
    if case.coating is not None:
        coating = make_coating(case, device)
        modules.append(coating)
    if case.bubble is not None:
        modules.append(make_bubble(case, device))
    particles = None
    if case.particles is not None:
        particles = make_particles(case, device)
        if fluid is not None:
            particles.couple(fluid.solver)  # installs its source hook
        modules.append(particles)
    handoff = bool(fluid is not None and bem is not None and getattr(case.bem, "handoff_to_fluid", False))
    mode = exchange if exchange is not None else os.environ.get("GPUCAV_EXCHANGE", "auto")
    return Simulation(case=case, modules=modules, fluid=fluid, nuclei=nuclei, particles=particles,
                      coating=coating, bem=bem, handoff=handoff, exchange=make_exchange(mode, fluid, coating))
