"""Time a fluid case's steps on MPI ranks with the blocking halo exchange and with the overlapped one
(fluid.halo_overlap, gpucav/fluid/solver.py), and check that both end bitwise in the same state.

    mpiexec -n 2 python tools/mpi_overlap_bench.py [CASE] [--cells 32] [--steps 10] [--repeat 3]
                                                    [--device cpu|cuda] [--set a.b=value ...]

One solver, one initial state; each repeat runs ``--steps`` steps of one fixed dt (eq. 22 at the start) first
blocking, then overlapped, from copies of that state, with a barrier before and after each run.  Printed per
mode (rank 0): the median wall time per step over the repeats (the slowest rank's), and the host time spent
inside the exchange calls per step (blocking: HaloExchange.fill; overlapped: start + finish, i.e. packing,
posting and waiting for what the interior faces did not hide).  Exit code 1 when the two modes' final states
differ anywhere on any rank.  CASE defaults to the 3D octant collapse (rayleigh_collapse_compressible_3d) with
--cells cells per axis.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from gpucav import cases, parallel  # noqa: E402
from gpucav.fluid.solver import FluidSolver  # noqa: E402


class ExchangeClock:
    """Host seconds spent in HaloExchange.fill / start and PendingHalo.finish (wrapped for the bench)."""

    def __init__(self):
        self.seconds = 0.0
        for cls, name in ((parallel.HaloExchange, "fill"), (parallel.HaloExchange, "start"),
                          (parallel.PendingHalo, "finish")):
            setattr(cls, name, self._timed(getattr(cls, name)))

    def _timed(self, fn):
        def wrapper(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t0
        return wrapper


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", nargs="?", default="rayleigh_collapse_compressible_3d")
    ap.add_argument("--cells", type=int, default=32, help="cells per axis (every axis of the case)")
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="a.b=value")
    a = ap.parse_args()
    wp.config.quiet = True
    probe = cases.build(a.case)
    sets = {f"fluid.axes.{i}.cells": str(a.cells) for i in range(probe.fluid.dim)}
    sets.update(cases.parse_sets(a.sets))
    case = cases.build(a.case, sets)
    sv = FluidSolver(case.fluid, precision=case.precision.value, driving=case.driving, device=a.device)
    if sv.par is None:
        print("mpi_overlap_bench: run it under mpiexec with 2 or more ranks", file=sys.stderr)
        return 2
    comm = sv.par.comm
    clock = ExchangeClock()
    start = sv.initial_state()
    memory = sv.boundaries.memory_state()  # a radiation far field's memory: every run starts from it
    dt = sv.max_dt(case.time.cfl)
    times = {False: [], True: []}
    inside = {False: [], True: []}
    final = {}
    for _ in range(max(1, a.repeat) + 1):  # the first round warms up (compiles, first touch); not timed
        for overlap in (False, True):
            sv.halo_overlap = overlap
            sv.boundaries.load_memory(memory)
            st, other = start.clone(), sv.new_state()
            wp.synchronize_device(a.device)
            comm.Barrier()
            clock.seconds = 0.0
            t0 = time.perf_counter()
            for _s in range(a.steps):
                sv.step(st, other, dt)
                st, other = other, st
            wp.synchronize_device(a.device)
            wall = time.perf_counter() - t0
            comm.Barrier()
            times[overlap].append(comm.allreduce(wall, op=parallel._mpi().MAX) / a.steps)
            inside[overlap].append(comm.allreduce(clock.seconds, op=parallel._mpi().MAX) / a.steps)
            final[overlap] = st.q.numpy().copy()
    same = comm.allreduce(int(np.array_equal(final[False], final[True])), op=parallel._mpi().MIN)
    if comm.Get_rank() == 0:
        t_b, t_o = (statistics.median(times[m][1:]) for m in (False, True))
        x_b, x_o = (statistics.median(inside[m][1:]) for m in (False, True))
        print(f"{a.case}: {case.fluid.axes[0].cells} cells per axis, {sv.par.size} ranks, blocks {sv.par.dims}, "
              f"{a.device}, {a.steps} steps x {a.repeat} repeats (after one warm-up round)")
        print(f"blocking   : {1e3 * t_b:8.2f} ms per step, {1e3 * x_b:7.2f} ms of it in the exchange calls")
        print(f"overlapped : {1e3 * t_o:8.2f} ms per step, {1e3 * x_o:7.2f} ms of it in the exchange calls")
        print(f"overlapped / blocking = {t_o / t_b:.3f}; per repeat blocking "
              f"{[round(1e3 * t, 2) for t in times[False][1:]]}, overlapped {[round(1e3 * t, 2) for t in times[True][1:]]} ms")
        print(f"final states: {'bitwise equal' if same else 'DIFFERENT'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
