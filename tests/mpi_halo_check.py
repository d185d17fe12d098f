"""Run under mpiexec by tests/test_mpi.py (exit code 0: every check held); ``mpi_halo_check.py cuda``: the same
checks on CUDA ranks (tools/mpi_overlap_gpu.sh).

1. The overlapped halo exchange (HaloExchange.start / finish) leaves the whole padded array, edge and corner
   ghosts included, bitwise as the blocking per-axis fill does, on several grids and decompositions (uneven
   blocks, periodic axes, 1D .. 3D).  Every cell starts random, ghosts too, so that a ghost the overlapped path
   missed or took from the wrong rank shows as a difference.
2. FluidSolver steps of sod and the 3D octant collapse (inviscid on every split path, viscous on two) with
   fluid.halo_overlap on end in the state and primitives of the same path with it off, bitwise, and the
   overlapped steps did go through start / finish."""
import sys

import numpy as np
import warp as wp
from mpi4py import MPI

from gpucav import cases
from gpucav.fluid.solver import FluidSolver
from gpucav.grid import Grid
from gpucav.parallel import Decomposition, HaloExchange, PendingHalo

SOLVER_CASES = [  # (case, --set overrides, split paths to try with the overlap)
    ("sod", {"fluid.axes.0.cells": "32"}, ("split",)),
    ("rayleigh_collapse_compressible_3d", {f"fluid.axes.{a}.cells": "12" for a in range(3)},
     ("split", "split_lean", "split_x", "pencil")),
    # viscous: the inner cells' velocity gradients also go before the exchange is finished
    ("rayleigh_collapse_compressible_3d", {**{f"fluid.axes.{a}.cells": "12" for a in range(3)},
                                           "fluid.viscous": "true", "fluid.materials.0.viscosity": "0.5",
                                           "fluid.materials.1.viscosity": "0.05"}, ("split", "split_x")),
]

CONFIGS = [  # (cells per axis, periodic per axis)
    ((9, 7, 6), (False, False, False)),
    ((8, 7, 5), (True, False, False)),
    ((6, 9, 8), (False, True, True)),
    ((11, 10), (False, False)),
    ((10, 9), (True, True)),
    ((13,), (False,)),
    ((12,), (True,)),
]


def main(device: str = "cpu") -> int:
    wp.config.quiet = True
    wp.init()
    comm = MPI.COMM_WORLD
    geometry = {1: "1d", 2: "2d_planar", 3: "3d"}
    bad = 0
    for cells, periodic in CONFIGS:
        grid = Grid(tuple(np.linspace(0.0, 1.0, n + 1) for n in cells), geometry[len(cells)], 2, device)
        dec = Decomposition.create(grid, periodic, comm=comm)
        block = dec.block_grid()
        ex = HaloExchange(dec, block, 3, wp.float64, device)
        rng = np.random.default_rng(1000 + dec.rank)
        start = rng.standard_normal((3,) + block.array_shape)
        blocking = wp.array(start, dtype=wp.float64, device=device)
        overlapped = wp.array(start, dtype=wp.float64, device=device)
        ex.fill(blocking)
        pending = ex.start(overlapped)
        pending.finish()
        same = np.array_equal(blocking.numpy(), overlapped.numpy())
        changed = not np.array_equal(blocking.numpy(), start)  # the exchange wrote ghosts (real work checked)
        ok = comm.allreduce(int(same), op=MPI.MIN)
        wrote = comm.allreduce(int(changed), op=MPI.MAX)
        if comm.rank == 0:
            print(f"cells {cells} periodic {periodic} dims {dec.dims}: "
                  f"{'equal' if ok else 'DIFFERENT'}, ghosts written {bool(wrote)}, {len(ex._direction_plan())} "
                  f"messages on rank 0")
        bad += (not ok) or (not wrote)
    bad += check_solver_steps(comm, device)
    return 1 if bad else 0


def check_solver_steps(comm, device: str, steps: int = 3) -> int:
    """Failures of the overlapped fluid steps against the blocking ones (see the module docstring, 2)."""
    finished = [0]
    plain_finish = PendingHalo.finish

    def counting_finish(self):
        finished[0] += 1
        return plain_finish(self)

    PendingHalo.finish = counting_finish
    bad = 0
    for name, sets, paths in SOLVER_CASES:
        case = cases.build(name, sets)
        sv = FluidSolver(case.fluid, precision=case.precision.value, driving=case.driving, device=device)
        if not sv.halo_overlap:  # the default under MPI
            print(f"{name}: halo_overlap is off by default on {comm.size} ranks")
            bad += 1
        start = sv.initial_state()
        memory = sv.boundaries.memory_state()  # the radiation far field's memory: every run starts from it
        dt = 0.5 * sv.max_dt(case.time.cfl)
        results = {}
        for path in paths:
            sv.set_path(path)
            for overlap in (False, True):
                sv.halo_overlap = overlap
                sv.boundaries.load_memory(memory)
                finished[0] = 0
                st, other = start.clone(), sv.new_state()
                for _ in range(steps):
                    sv.step(st, other, dt)
                    st, other = other, st
                results[(path, overlap)] = (st.q.numpy().copy(), sv.w.numpy().copy(), finished[0])
        for (path, overlap), (q, w, n) in results.items():
            ref_q, ref_w, _n = results[(path, False)]  # (the paths agree bitwise inviscid only)
            same = np.array_equal(q, ref_q) and np.array_equal(w, ref_w)
            went = n == (len(sv.rk) * steps if overlap else 0)  # one pending exchange a stage when overlapped
            ok = comm.allreduce(int(same and went), op=MPI.MIN)
            if comm.rank == 0:
                print(f"{name}{' viscous' if sv.viscous else ''} {path} overlap={overlap}: {'equal' if ok else 'DIFFERENT'} to {path} blocking "
                      f"({n} finish calls on rank 0)")
            bad += not ok
    PendingHalo.finish = plain_finish
    return bad


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:2]))
