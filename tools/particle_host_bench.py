"""Host time of the particle module's step (issue 15: the 3D bubble-particle cases are host-bound on the GPU).

Builds a case (default fig21_particle_d5 at its GPU cell 0.8 um) with ``build_simulation`` and measures
``ParticlesModule.step`` and its parts with wrappers (perf_counter and the thread's CPU time), two ways:

* ``--mode run`` (default): the real loop for ``--steps`` coupled steps (the fluid steps in between, so the
  caches are as cold as in a run); every call of the wrapped functions is timed;
* ``--mode loop``: ``step(t, dt)`` called ``--steps`` times in a row on the initial fluid state (warm caches,
  no fluid step), repeated ``--repeats`` times.

Parts: ``probe_plan`` (surface.py), ``sample`` (coupling.py: the probe upload, the sample_probes kernel and the
three reads back), ``integrate`` (surface.py), ``advance`` (rigid.py, the contact sub-steps), ``update_bodies``
(the device body table), ``events`` (EventLog.update); ``forces`` is probe_plan + sample + integrate + the
cell-size look-up.  On the CPU the sample_probes kernel's compute is inside ``sample``; on CUDA it is a
launch and three small reads (the reads wait for the device).

The code measured is whatever ``gpucav`` imports from the working directory: run it from an old worktree
(``cd /tmp/wt && python /work/main/tools/particle_host_bench.py``) to measure the old code the same way.

    nice -n 10 .venv/bin/python tools/particle_host_bench.py --steps 40 [--param cell=0.8e-6] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path.cwd()))  # measure the gpucav of the working directory (an old worktree too)

from gpucav import cases  # noqa: E402
from gpucav.device import select  # noqa: E402
from gpucav.particles import adapter as padapter, coupling as pcoupling, rigid as prigid  # noqa: E402
from gpucav.simulation import build_simulation  # noqa: E402

PARTS = ("step", "forces", "probe_plan", "sample", "integrate", "advance", "update_bodies", "events")


class Timers:
    """Wrap functions of the particle modules; each call's wall and thread-CPU seconds go to a list."""

    def __init__(self):
        self.wall = {k: [] for k in PARTS}
        self.cpu = {k: [] for k in PARTS}
        self.on = True

    def wrap(self, owner, attr: str, name: str):
        fn = getattr(owner, attr)
        timers = self

        def timed(*a, **k):
            if not timers.on:
                return fn(*a, **k)
            c0, w0 = time.thread_time(), time.perf_counter()
            out = fn(*a, **k)
            timers.wall[name].append(time.perf_counter() - w0)
            timers.cpu[name].append(time.thread_time() - c0)
            return out

        setattr(owner, attr, timed)

    def install(self):
        self.wrap(padapter.ParticlesModule, "step", "step")
        self.wrap(pcoupling.FluidCoupling, "forces", "forces")
        self.wrap(pcoupling, "probe_plan", "probe_plan")
        self.wrap(pcoupling.FluidCoupling, "sample", "sample")
        self.wrap(pcoupling, "integrate", "integrate")
        self.wrap(prigid.RigidBodies, "advance", "advance")
        self.wrap(pcoupling.FluidCoupling, "update_bodies", "update_bodies")
        self.wrap(prigid.EventLog, "update", "events")

    def reset(self):
        for d in (self.wall, self.cpu):
            for v in d.values():
                v.clear()

    def table(self, steps: int) -> dict:
        """Per coupled step: the sum of a part's calls over the run / steps [us] (wall, cpu) and calls."""
        return {k: {"wall_us": 1e6 * float(np.sum(self.wall[k])) / steps,
                    "cpu_us": 1e6 * float(np.sum(self.cpu[k])) / steps,
                    "calls_per_step": len(self.wall[k]) / steps} for k in PARTS}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="fig21_particle_d5")
    ap.add_argument("--param", action="append", default=[], help="name=value of make_case (default cell=0.8e-6)")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="a.b=value case override")
    ap.add_argument("--mode", choices=("run", "loop"), default="run")
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=5, help="loop mode: repetitions of --steps calls")
    ap.add_argument("--device", default="cpu", help="cpu (default) or cuda; on cuda, sample's reads wait for the device "
                    "(run mode: for the fluid step queued before it too)")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    params = dict(p.split("=", 1) for p in (a.param or ["cell=0.8e-6"]))
    sets = ["output.samples=2", "output.plots=false", "output.checkpoints=0", "output.vtk_frames=0"] + a.sets
    case = cases.build(a.case, cases.parse_sets(sets), params)
    device = select(a.device)
    sim = build_simulation(case, device)
    pm = sim.particles
    timers = Timers()
    timers.install()
    out = {"case": a.case, "params": params, "mode": a.mode, "steps": a.steps, "code": str(Path.cwd()),
           "device": a.device}
    if a.mode == "run":
        timers.on = False
        # the loop of Simulation.advance by steps (no output events): one untimed step first (kernel loads)
        for k in range(a.steps + 1):
            if k == 1:
                timers.on = True
                timers.reset()
            live = sim.active()
            dt = min([sim.case.time.dt_max] + [m.max_dt(sim.t) for m in live])
            sim._step(live, dt)
            sim.t += dt
            sim.step_count += 1
        out["per_step"] = timers.table(a.steps)
        out["t"] = sim.t
    else:
        dt = min([sim.case.time.dt_max] + [m.max_dt(0.0) for m in sim.active()])
        pm.step(0.0, dt)  # warm-up
        reps = []
        for _r in range(a.repeats):
            timers.reset()
            for k in range(a.steps):
                pm.step(k * dt, dt)
            reps.append(timers.table(a.steps))
        out["repeats"] = reps
        out["per_step"] = {k: {f: float(np.median([r[k][f] for r in reps])) for f in ("wall_us", "cpu_us",
                                                                                        "calls_per_step")}
                           for k in PARTS}
        out["spread_step_cpu_us"] = [float(min(r["step"]["cpu_us"] for r in reps)),
                                     float(max(r["step"]["cpu_us"] for r in reps))]
    film = None
    if pm.coupling is not None:
        R = pm.bodies.rotation()
        s = pm.coupling.surfaces[0]
        d = pm.coupling.offset * pm.coupling.cell_size(pm.bodies.x[0])
        plan = pcoupling.probe_plan(s, pm.bodies.x[0], R[0], d, geometry=pm.coupling.geometry,
                                    wall_axis=pm.coupling.wall_axis, wall=pm.coupling.wall, h_wall=pm.coupling.h_wall)
        film = {"quadrature_points": len(plan.x), "probes": len(plan.probes), "film_points": int((plan.viscous == 0).sum())}
    out["plan"] = film
    print(f"{a.case} {params} on {a.device}, mode {a.mode}, {a.steps} steps, code {out['code']}, plan {film}")
    print(f"{'part':<14} {'wall us/step':>13} {'cpu us/step':>12} {'calls/step':>10}")
    for k, v in out["per_step"].items():
        print(f"{k:<14} {v['wall_us']:13.1f} {v['cpu_us']:12.1f} {v['calls_per_step']:10.2f}")
    if "spread_step_cpu_us" in out:
        lo, hi = out["spread_step_cpu_us"]
        print(f"step cpu us over the {a.repeats} repeats: {lo:.1f} .. {hi:.1f}")
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
