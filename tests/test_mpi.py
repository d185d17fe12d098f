"""MPI domain decomposition (gpucav/parallel): N-rank runs equal the one-rank run.

Each test launches ``mpiexec -n N python -m gpucav.cli run CASE`` as a subprocess on CPU ranks and compares
the outputs with the one-rank run of the same case.  The fluid is bitwise equal: every kernel sees the
same numbers in a block as in the whole grid (ghosts at internal sides are the neighbours' cells, face
and slope-weight arrays are slices of the global ones), dt is a global minimum (exact) and every summary
is computed from gathered global arrays in the one-rank order.  MPICH is told to throttle its busy
polling so that 4 ranks share the 2 CI cores.
"""
from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gpucav.io import h5

MPIEXEC = shutil.which("mpiexec", path=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))
pytestmark = pytest.mark.skipif(importlib.util.find_spec("mpi4py") is None or MPIEXEC is None,
                                reason="mpi4py / mpiexec not installed (pip install 'gpucav[mpi]')")

#: MPICH: sleep instead of spinning when a rank waits (more ranks than cores)
ENV = {"MPIR_CVAR_CH4_PROGRESS_THROTTLE": "1", "MPIR_CVAR_CH4_PROGRESS_THROTTLE_NO_PROGRESS_COUNT": "64",
       "OMPI_MCA_mpi_yield_when_idle": "1", "PYTHONUNBUFFERED": "1"}
QUIET = ["--set", "output.plots=false", "--set", "output.samples=3"]
SOD = ["--set", "fluid.axes.0.cells=32", "--set", "time.t_end=0.05"]  # < 40 cells: no convergence reruns
R3D = ["--set", "fluid.axes.0.cells=12", "--set", "fluid.axes.1.cells=12", "--set", "fluid.axes.2.cells=12",
       "--set", "time.t_end=2e-8"]


def run(n: int, case: str, out: Path, *args: str, restart: Path | None = None) -> Path:
    cmd = [sys.executable, "-m", "gpucav.cli", "run", case, "--device", "cpu", "--no-progress", "--out", str(out),
           *QUIET, *args]
    if restart is not None:
        cmd += ["--restart", str(restart)]
    if n > 1:
        cmd = [MPIEXEC, "-n", str(n), *cmd]
    res = subprocess.run(cmd, env={**os.environ, **ENV}, capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, f"{' '.join(cmd)}\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    return out


def summary(out: Path) -> dict:
    return {k: v["value"] for k, v in json.loads((out / "summary.json").read_text()).items()}


def global_q(ckpt: Path) -> np.ndarray:
    """The interior conserved state of a checkpoint, one-rank or pieces."""
    state, case = h5.read_checkpoint(ckpt)
    if "fluid/block_pieces" not in state:
        q = state["fluid/q"]
        h = 2
        dim = q.ndim - 1 - sum(1 for s in q.shape[1:] if s == 1)
        sl = [slice(None)] + [slice(h, -h) if s > 1 else slice(None) for s in q.shape[1:]]
        return q[tuple(sl)]
    pieces = state["fluid/block_pieces"]
    lo = [p["block_lo"] for p in pieces]
    hi = [p["block_hi"] for p in pieces]
    n = np.max(np.array(hi), axis=0)
    dim = len(n)
    nz, ny, nx = [int(n[a]) if a < dim else 1 for a in (2, 1, 0)]
    out = np.full((pieces[0]["block_q"].shape[0], nz, ny, nx), np.nan)
    for a, b, p in zip(lo, hi, pieces):
        box = tuple(slice(int(a[ax]), int(b[ax])) if ax < dim else slice(0, 1) for ax in (2, 1, 0))
        out[(slice(None),) + box] = p["block_q"]
    assert np.isfinite(out).all(), "the pieces do not cover the grid"
    return out


@pytest.fixture(scope="module")
def sod(tmp_path_factory):
    """The tube on one rank and on two (checkpoint half-way): the runs the sod tests compare."""
    base = tmp_path_factory.mktemp("sod")
    return (run(1, "sod", base / "one", *SOD, "--set", "output.checkpoints=2"),
            run(2, "sod", base / "two", *SOD, "--set", "output.checkpoints=2"))


def test_sod_two_ranks_bitwise(sod):
    one, two = sod
    assert summary(two) == summary(one)
    assert np.array_equal(global_q(two / "checkpoints" / "final.h5"), global_q(one / "checkpoints" / "final.h5"))
    assert len(list((two / "checkpoints").glob("final.p*.h5"))) == 2


@pytest.mark.parametrize("ranks", [4])  # (2 -> 1 rank too until 2026-12-25: the 60 s budget of the
def test_restart_on_another_rank_count(sod, tmp_path, ranks):  # multi-rank tests; test_mpi_nuclei.py restarts 2 -> 1)
    """The two-rank checkpoint half-way, continued on 4 ranks, ends bitwise where the one-rank run ends."""
    one, two = sod
    out = run(ranks, "sod", tmp_path / "again", *SOD, "--set", "output.checkpoints=2",
              restart=two / "checkpoints" / "ckpt_0001.h5")
    assert np.array_equal(global_q(out / "checkpoints" / "final.h5"), global_q(one / "checkpoints" / "final.h5"))
    assert summary(out) == summary(one)


def test_viscous_3d_two_ranks_bitwise(tmp_path):
    """Viscous stresses across the internal block side: the face there averages both cells' tangential gradients
    (the far one from the halo), as one rank does, so the state is bitwise the same.  Before 2026-12-25 the internal
    side took the one-sided physical-wall rule (~3e-12 relative here, ~25 % of the local viscous force on a
    Taylor-Green field)."""
    visc = ["--set", "fluid.viscous=true", "--set", "fluid.materials.0.viscosity=0.5",
            "--set", "fluid.materials.1.viscosity=0.05"]
    # 8^3 cells (blocks of 4 x 8 x 8) to R3D's t_end, 200 steps: was 12^3 to 1e-7 s (~2000 steps) for the same
    # check, any non-zero viscous flux through the internal side must come out bitwise (the 60 s budget)
    grid = [x for a in range(3) for x in ("--set", f"fluid.axes.{a}.cells=8")]
    one = run(1, "rayleigh_collapse_compressible_3d", tmp_path / "one", *R3D, *visc, *grid)
    two = run(2, "rayleigh_collapse_compressible_3d", tmp_path / "two", *R3D, *visc, *grid)
    assert summary(two) == summary(one)
    assert np.array_equal(global_q(two / "checkpoints" / "final.h5"), global_q(one / "checkpoints" / "final.h5"))


@pytest.fixture(scope="module")
def r3d_one(tmp_path_factory):
    """The 3D octant collapse on one rank (with a VTK frame): the reference of the 3D multi-rank tests."""
    return run(1, "rayleigh_collapse_compressible_3d", tmp_path_factory.mktemp("r3d") / "one", *R3D,
               "--set", "output.vtk_frames=1")


def test_rayleigh_3d_four_ranks_bitwise(tmp_path, r3d_one):
    """3D octant (symmetry planes, radiation far field, stretched axes) on a 2 x 2 x 1 decomposition (the default
    fluid.halo_overlap: the exchange overlapped with the faces that need no halo)."""
    one = r3d_one
    four = run(4, "rayleigh_collapse_compressible_3d", tmp_path / "four", *R3D, "--set", "output.vtk_frames=1")
    assert summary(four) == summary(one)
    assert np.array_equal(global_q(four / "checkpoints" / "final.h5"), global_q(one / "checkpoints" / "final.h5"))
    pv = pytest.importorskip("pyvista")
    serial = pv.read(str(sorted((one / "vtk").glob("fluid_*.vtr"))[-1]))
    joined = pv.read(str(sorted((four / "vtk").glob("fluid_*.pvtr"))[-1]))
    assert joined.n_cells == serial.n_cells
    for name in ("p", "rho", "vorticity_z"):
        np.testing.assert_array_equal(np.asarray(joined.cell_data[name]), np.asarray(serial.cell_data[name]))
    assert "fluid_00000.pvtr" in (four / "fluid.pvd").read_text()


@pytest.mark.parametrize("ranks", [4])  # (2 ranks too until 2026-12-25; 4 ranks split 1D grids 4 ways and 2D / 3D
def test_overlapped_halo_equals_blocking(ranks):  # ones 2 x 2, with the edge and corner messages 2 ranks lack)
    """tests/mpi_halo_check.py on 4 ranks: the nonblocking exchange (edges and corners sent directly)
    leaves every padded cell as the blocking per-axis fill does, on 1D-3D grids with uneven blocks and periodic
    axes; and FluidSolver steps of sod and the 3D octant on every split path end bitwise in the same state with
    fluid.halo_overlap on as off, the overlapped ones through one pending exchange a stage."""
    cmd = [MPIEXEC, "-n", str(ranks), sys.executable, str(Path(__file__).with_name("mpi_halo_check.py"))]
    res = subprocess.run(cmd, env={**os.environ, **ENV}, capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, f"{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    lines = [x for x in res.stdout.splitlines() if ": equal" in x]
    assert len(lines) == 7 + 2 + 8 + 4 and "DIFFERENT" not in res.stdout, res.stdout


def test_rayleigh_3d_two_ranks_blocking(tmp_path, r3d_one):
    """The 2 x 1 x 1 run with the blocking exchange (fluid.halo_overlap=false) is bitwise equal to one rank
    (summary and final state).  The overlapped exchange on 2 ranks: test_viscous_3d_two_ranks_bitwise (the default
    exchange) and mpi_halo_check.py (overlapped vs blocking steps on every split path), on 4 ranks the test above."""
    out = run(2, "rayleigh_collapse_compressible_3d", tmp_path / "blocking", *R3D, "--set", "fluid.halo_overlap=false")
    assert summary(out) == summary(r3d_one)
    assert np.array_equal(global_q(out / "checkpoints" / "final.h5"), global_q(r3d_one / "checkpoints" / "final.h5"))


def test_halo_overlap_setting_is_checked(tmp_path):
    """A value that is not true/false is a ConfigError naming the field (exit code 2, nothing run)."""
    res = subprocess.run([sys.executable, "-m", "gpucav.cli", "run", "sod", "--device", "cpu", "--no-progress",
                          "--out", str(tmp_path / "bad"), "--set", "fluid.halo_overlap=sometimes"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert "fluid.halo_overlap" in res.stderr + res.stdout and "true/false" in res.stderr + res.stdout
