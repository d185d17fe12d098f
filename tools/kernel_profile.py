"""Per-kernel GPU time of a case's coupled step (Warp's CUDA activity timing), to find the kernel that
dominates a slow run.

    python tools/kernel_profile.py CASE [--param name=value ...] [--set a.b=value ...] [--steps 10] [--warm 5]
                                   [--restart CHECKPOINT]

Builds the case's Simulation on CUDA (outputs off), takes ``--warm`` coupled steps (compilation, first-touch),
then times ``--steps`` steps with ``wp.timing_begin(cuda_filter=wp.TIMING_ALL)`` and prints the wall time per
step, the recorded device time per step and the kernels / copies sorted by their time per step.  A wall time
well above the device time means the host (Python, launches, the per-step reads that wait for the device: the
memcpy DtoH rows) holds the step.  ``--restart`` loads a run's checkpoint first (the same case options as the
run), to profile a late state, e.g. a cavitating jet whose nuclei have grown; with nuclei the largest and the
mean sub-step count per flow step and the deposit reach are printed (the nuclei step kernel lasts as long as its
slowest bubble); last, every module's step limit at the final state (which one sets dt).

First use (H200, 2026-12-25, 9886009): fig08_submerged_jet 3D at 24 cells per D (17.7M cells) took 60 ms per
step, 49 ms of it in add_viscous_divergence (fixed in 1da92f7: compile-time N and D).
"""
from __future__ import annotations

import argparse
import collections
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def case_arguments(ap: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """CASE, --param, --set: the case options of this tool and of tools/visc_kernel_bench.py."""
    ap.add_argument("case")
    ap.add_argument("--param", action="append", default=[], metavar="name=value")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="a.b=value")
    return ap


def quiet_simulation(a, device: str):
    """The case of parsed ``case_arguments`` as a Simulation on ``device``, without outputs (no VTK, samples
    or checkpoints: only the steps are timed)."""
    from gpucav import cases
    from gpucav.device import select
    from gpucav.simulation import build_simulation

    sets = {"output.vtk_frames": "0", "output.samples": "2", "output.checkpoints": "0", **cases.parse_sets(a.sets)}
    return build_simulation(cases.build(a.case, sets, a.param), select(device))


def stirred_fluid(a):
    """(sim, solver, state) for a kernel bench: ``quiet_simulation(a, a.device)``'s fluid solver with the case's
    initial primitives (ghosts filled) plus a seeded random velocity of up to 1 m/s in every padded cell, so that
    the compared fluxes and stresses are not zero where a case starts at rest (the values do not change a
    kernel's work)."""
    import numpy as np

    from gpucav.fluid.solver import FluidSolver

    sim = quiet_simulation(a, a.device)
    sv = next(getattr(m, "solver") for m in sim.modules if isinstance(getattr(m, "solver", None), FluidSolver))
    state = next(m.state for m in sim.modules if getattr(m, "solver", None) is sv)
    sv.update_primitives(state.q, 0.0)
    w = sv.w.numpy()
    u = slice(2 * sv.nmat, 2 * sv.nmat + sv.dim)
    w[u] += np.random.default_rng(7).uniform(-1.0, 1.0, w[u].shape)
    sv.w.assign(w.astype(sv.np_real))
    return sim, sv, state


def time_launches(fn, reps: int, device) -> float:
    """Mean milliseconds of one call of ``fn`` (kernel launches) after 3 warm-up calls: CUDA events on a GPU,
    the wall clock around a final synchronize on the CPU."""
    import warp as wp

    for _ in range(3):
        fn()
    wp.synchronize()
    if wp.get_device(device).is_cuda:
        e0, e1 = wp.Event(device, enable_timing=True), wp.Event(device, enable_timing=True)
        wp.record_event(e0)
        for _ in range(reps):
            fn()
        wp.record_event(e1)
        wp.synchronize()
        return wp.get_event_elapsed_time(e0, e1) / reps
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    wp.synchronize()
    return 1e3 * (time.perf_counter() - t0) / reps


def run_all(fns):
    """One callable that calls each of ``fns`` (a dict of launches) in order."""
    def run():
        for fn in fns.values():
            fn()
    return run


def main(argv=None) -> int:
    ap = case_arguments(argparse.ArgumentParser(description=__doc__.splitlines()[0]))
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--warm", type=int, default=5)
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--device", default="cuda", help="cuda (cpu only checks the script: nothing is timed there)")
    ap.add_argument("--restart", default=None, metavar="CHECKPOINT", help="start from this checkpoint of the case")
    a = ap.parse_args(argv)

    import warp as wp

    sim = quiet_simulation(a, a.device)
    if a.restart:
        from gpucav.io import h5

        state, _ = h5.read_checkpoint(a.restart)
        sim.load_state_dict(state)
        print(f"from {a.restart}: t = {sim.t:.6e} s, step {sim.step_count}")

    def steps(n: int) -> None:
        for _ in range(n):
            live = sim.active()
            dt = min(m.max_dt(sim.t) for m in live)
            sim._step(live, dt)
            sim.t += dt
            sim.step_count += 1

    steps(a.warm)
    wp.synchronize()
    wp.timing_begin(cuda_filter=wp.TIMING_ALL)
    t0 = time.perf_counter()
    steps(a.steps)
    wp.synchronize()
    wall = (time.perf_counter() - t0) / a.steps
    results = wp.timing_end()
    agg: dict = collections.defaultdict(lambda: [0, 0.0])
    for r in results:
        e = agg[r.name[:100]]
        e[0] += 1
        e[1] += r.elapsed
    total = sum(v[1] for v in agg.values()) / a.steps
    print(f"{a.case} on {wp.get_device(a.device).name}: wall {1e3 * wall:.2f} ms per step, device time recorded "
          f"{total:.2f} ms per step ({a.steps} steps after {a.warm})")
    for name, (count, ms) in sorted(agg.items(), key=lambda kv: -kv[1][1])[:a.top]:
        print(f"  {ms / a.steps:9.3f} ms  {count / a.steps:5.1f} x  {name}")
    nuclei_stats(sim)
    limits = ", ".join(f"{type(m).__name__} {m.max_dt(sim.t):.3e} s" for m in sim.active())
    print(f"step limits at t = {sim.t:.6e} s: {limits}")
    return 0


def nuclei_stats(sim) -> None:
    """The last flow step's sub-steps per bubble (largest, mean over the active ones) and the deposit reach."""
    import numpy as np

    solver = getattr(getattr(sim, "nuclei", None), "solver", None)
    if solver is None or not hasattr(solver, "substeps"):
        return
    act = solver.active.numpy().astype(bool)
    if not act.any():
        return
    ss, R = solver.substeps.numpy()[act], solver.R.numpy()[act]
    print(f"nuclei: {int(act.sum())} active, sub-steps in the last flow step: max {int(ss.max())}, mean {ss.mean():.2f}, "
          f"99.9th percentile {np.percentile(ss, 99.9):.0f}; deposit reach {int(solver.maxima.numpy()[0])} cells; "
          f"R max {R.max():.3e} m")


if __name__ == "__main__":
    sys.exit(main())
