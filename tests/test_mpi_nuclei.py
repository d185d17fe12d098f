"""Two-way nuclei on several MPI ranks (gpucav/nuclei/distributed.py) equal the one-rank run bitwise.

The case (tests/data/mpi_nuclei_stream.py): nuclei carried by a uniform stream across the block faces of
a 2-rank (x) and a 2 x 2-rank (x, y) split, stencils of +-5 cells (wider than the fluid halo, about a
block wide), injection through x_lo, removal through x_hi, a symmetry plane with a nucleus on it.  Each
run is ``mpiexec -n N python -m gpucav.cli run`` on CPU ranks (one rank: run_case in the test's process).  Expected: bitwise equality of the summary,
the series, the final fluid state and every nuclei array of the final checkpoint (a rank-count-independent
one-rank checkpoint: slot = ident).  Why bitwise is possible: every per-nucleus operation does the same
arithmetic wherever the nucleus lives; sampling reads the same cell values (the neighbours' cells); the
deposit sums, per cell, the same nuclei in the same (home cell, ident) order as one rank's (cell, slot)
order; reductions are maxima or integer sums.  A 2-rank checkpoint taken half-way, continued on one
rank, ends bitwise where the one-rank run ends.
"""
from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gpucav import cases
from gpucav.device import select
from gpucav.fluid.options import Geometry
from gpucav.io import h5
from gpucav.nuclei.distributed import DistributedNucleiModule
from gpucav.contracts import BlowUp
from gpucav.fluid.distributed import make_module as make_fluid
from gpucav.runner import run_case
from gpucav.schema import ConfigError
from gpucav.simulation import Simulation, build_simulation

HERE = Path(__file__).resolve().parent
CASE = str(HERE / "data" / "mpi_nuclei_stream.py")
MPIEXEC = shutil.which("mpiexec", path=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))
pytestmark = pytest.mark.skipif(importlib.util.find_spec("mpi4py") is None or MPIEXEC is None,
                                reason="mpi4py / mpiexec not installed (pip install 'gpucav[mpi]')")

#: MPICH: sleep instead of spinning when a rank waits (more ranks than cores)
ENV = {"MPIR_CVAR_CH4_PROGRESS_THROTTLE": "1", "MPIR_CVAR_CH4_PROGRESS_THROTTLE_NO_PROGRESS_COUNT": "64",
       "OMPI_MCA_mpi_yield_when_idle": "1", "PYTHONUNBUFFERED": "1"}
ARGS = ["--set", "output.plots=false", "--set", "output.samples=5", "--set", "output.checkpoints=1",
        "--set", "output.vtk_frames=2"]
FACE_X, FACE_Y = 160e-6, 120e-6  # the block faces of the 2-rank (x) and 2 x 2-rank (x, y) splits [m]


def run(n: int, out: Path, restart: Path | None = None) -> Path:
    """The case on n ranks (one rank: in this process, which spares the CLI's ~4 s start)."""
    if n == 1:
        case = cases.build(CASE, cases.parse_sets(ARGS[1::2]))
        run_case(case, out, select("cpu"), restart=restart, progress=False)
        return out
    cmd = [MPIEXEC, "-n", str(n), sys.executable, "-m", "gpucav.cli", "run", CASE, "--device", "cpu", "--no-progress",
           "--out", str(out), *(a for kv in ARGS[1::2] for a in ("--set", kv))]
    cmd += ["--restart", str(restart)] if restart is not None else []
    res = subprocess.run(cmd, env={**os.environ, **ENV}, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, f"{' '.join(cmd)}\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    return out


def summary(out: Path) -> dict:
    return {k: v["value"] for k, v in json.loads((out / "summary.json").read_text()).items()}


def final(out: Path) -> dict:
    return h5.read_checkpoint(out / "checkpoints" / "final.h5")[0]


def fluid_q(state: dict) -> np.ndarray:
    """The interior conserved state, from a one-rank checkpoint or from the pieces of an MPI one."""
    if "fluid/block_pieces" not in state:
        return state["fluid/q"][:, 2:-2, 2:-2, 2:-2]
    pieces = state["fluid/block_pieces"]
    n = np.max([p["block_hi"] for p in pieces], axis=0)
    out = np.full((pieces[0]["block_q"].shape[0], n[2], n[1], n[0]), np.nan)
    for p in pieces:
        lo, hi = p["block_lo"], p["block_hi"]
        out[:, lo[2]:hi[2], lo[1]:hi[1], lo[0]:hi[0]] = p["block_q"]
    assert np.isfinite(out).all(), "the pieces do not cover the grid"
    return out


def assert_same_run(out: Path, ref: Path) -> None:
    assert summary(out) == summary(ref)
    a, b = final(out), final(ref)
    assert np.array_equal(fluid_q(a), fluid_q(b))
    nuclei = sorted(k for k in b if k.startswith("nuclei/"))
    assert sorted(k for k in a if k.startswith("nuclei/")) == nuclei
    differ = [k for k in nuclei if not np.array_equal(np.asarray(a[k]), np.asarray(b[k]), equal_nan=True)]
    assert differ == [], differ
    sa, sb = h5.read_series(out / "series.h5"), h5.read_series(ref / "series.h5")
    assert sorted(sa) == sorted(sb)
    assert [k for k in sb if not np.array_equal(sa[k], sb[k], equal_nan=True)] == []


def test_one_block_module_equals_the_plain_module_and_names_a_broken_nucleus():
    """DistributedNucleiModule on a single block (no MPI: the wide box, ghosts and migration degenerate to this
    rank) runs the case bitwise like NucleiModule; a broken radius stops it with the nucleus's ident.  (First in
    the file: it compiles the block kernels once here, not in every rank of the runs below.)"""
    case = cases.build(CASE, {"output.samples": "3"})
    dev = select("cpu")
    plain = build_simulation(case, dev)
    fluid = make_fluid(case, dev)
    nuclei = DistributedNucleiModule(case, dev)
    nuclei.couple(fluid)
    block = Simulation(case=case, modules=[fluid, nuclei], fluid=fluid, nuclei=nuclei)
    for sim in (plain, block):
        sim.advance(case.time.t_end / 2)
    a, b = plain.state_dict(), block.state_dict()
    assert sorted(a) == sorted(b)
    assert [k for k in a if not np.array_equal(np.asarray(a[k]), np.asarray(b[k]), equal_nan=True)] == []
    s = nuclei.solver
    ident = s.ident[: s.count].numpy()
    slot = int(np.flatnonzero(s.active[: s.count].numpy())[-1])
    R = s.R.numpy().copy()
    R[slot] = np.nan
    s.R.assign(R)
    with pytest.raises(BlowUp, match=f"nucleus {int(ident[slot])} in cell"):
        block.advance()


def test_what_is_not_decomposed_is_refused_with_the_field_named():
    """r-z nuclei and nucleus <-> gas conversion stop a several-rank run at once (ConfigError: exit code 2 on
    every rank, the message names the section); checked before any MPI call, so one process shows it."""
    base = cases.build(CASE, {})
    rz = dataclasses.replace(base, fluid=dataclasses.replace(base.fluid, geometry=Geometry.AXISYMMETRIC))
    with pytest.raises(ConfigError, match="nuclei: on several MPI ranks only on a 3D grid"):
        DistributedNucleiModule(rz, select("cpu"))
    with pytest.raises(ConfigError, match="nuclei.conversion: not supported on several MPI ranks"):
        DistributedNucleiModule(cases.build("nuclei_conversion", {}), select("cpu"))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """One rank and two from t = 0; four restarted from the one-rank checkpoint half-way (the load on several
    ranks and the 2 x 2 split over the half in which the nuclei cross both block faces)."""
    base = tmp_path_factory.mktemp("mpi_nuclei")
    one = run(1, base / "ranks1")
    return {1: one, 2: run(2, base / "ranks2"), 4: run(4, base / "ranks4", restart=one / "checkpoints" / "ckpt_0001.h5")}


def test_the_case_moves_nuclei_across_the_block_faces(runs):
    """Guard: the one-rank run exercises what the others must reproduce (else equality proves little)."""
    spec = importlib.util.spec_from_file_location("mpi_nuclei_stream", CASE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    x0 = mod._positions()
    mid = h5.read_checkpoint(runs[1] / "checkpoints" / "ckpt_0001.h5")[0]["nuclei/pos"][: len(x0)]
    st = final(runs[1])
    used = int(st["nuclei/counts"][0])
    x1, act = st["nuclei/pos"][: len(x0)], st["nuclei/active"][: len(x0)] != 0
    # into the high-x block (2 ranks) and into the low-y blocks (2 x 2), both after the restart of the 4 ranks
    assert np.sum(act & (mid[:, 0] < FACE_X) & (x1[:, 0] >= FACE_X)) >= 3
    assert np.sum(act & (mid[:, 1] >= FACE_Y) & (x1[:, 1] < FACE_Y)) >= 3
    s = summary(runs[1])
    assert s["nuclei_injected"] == used - len(x0) == 5 and s["nuclei_removed"] >= 1
    assert s["steps"] >= 10  # a multi-step run (20 when written: the two-way step limit sets the count)


@pytest.mark.parametrize("ranks", [2, 4])
def test_ranks_equal_one_rank_bitwise(runs, ranks):
    assert_same_run(runs[ranks], runs[1])
    assert len(list((runs[ranks] / "checkpoints").glob("final.p*.h5"))) == ranks
    pv = pytest.importorskip("pyvista")
    one, many = (pv.read(str(sorted((runs[n] / "vtk").glob("nuclei_*.vtp"))[-1])) for n in (1, ranks))
    assert many.n_points == one.n_points > 0
    np.testing.assert_array_equal(np.asarray(many.points), np.asarray(one.points))
    for name in ("R", "velocity", "p_enc", "id"):
        np.testing.assert_array_equal(np.asarray(many.point_data[name]), np.asarray(one.point_data[name]))


def test_restart_two_ranks_on_one(runs, tmp_path):
    """The 2-rank checkpoint half-way, continued on one rank, ends bitwise where the one-rank run ends."""
    out = run(1, tmp_path / "again", restart=runs[2] / "checkpoints" / "ckpt_0001.h5")
    assert_same_run(out, runs[1])


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [3, 4])
def test_whole_run_on_more_ranks_bitwise(runs, tmp_path, ranks):
    """From t = 0 on 4 ranks (2 x 2), and on 3 (x split 6 | 5 | 5: the +-6-cell sampling box of a block reaches
    through the next block into the one after it)."""
    assert_same_run(run(ranks, tmp_path / f"ranks{ranks}"), runs[1])
