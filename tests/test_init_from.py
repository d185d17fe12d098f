"""--init-from: a run starts from another run's checkpoint on another grid (gpucav/fluid/prolong.py).

Interpolation: a linear state is reproduced to round-off on stretched axes, a constant state and the same
grid bit for bit, clamping beyond the source's edge centres; end to end: the same-grid init-from equals a
restart, a 4 -> 8 cells/D jet chain starts at the checkpoint's time; bad input exits 2 and writes nothing.
"""
from __future__ import annotations

import json
from dataclasses import replace

import h5py
import numpy as np
import pytest

from gpucav.cli import main
from gpucav.fluid import prolong
from gpucav.grid import Grid, sinh_faces
from gpucav.schema import ConfigError

NMAT = 2


def _grid(n, lo=0.0, hi=1.0, beta=(2.0, 1.5, 0.0)):
    """A 3D grid whose x and y axes are sinh-stretched (clustered at 0.8 and 0.3), z uniform."""
    faces = (sinh_faces(lo, hi, n[0], beta[0], 0.8), sinh_faces(lo, hi, n[1], beta[1], 0.3),
             sinh_faces(lo, hi, n[2], beta[2], 0.5))
    return Grid(faces, "3d", halo=0)


def _linear_state(grid):
    """A valid 2-material 3D state whose per-material conserved variables and momenta are linear in x, y, z
    and whose E = sum alpha rho e + |rho u|^2 / (2 rho) is consistent (as the solver's states are)."""
    x, y, z = grid.mesh()
    a0 = 0.3 + 0.2 * x + 0.1 * y - 0.05 * z
    ar = np.stack([800.0 + 50 * x - 20 * y + 10 * z, 1.2 + 0.3 * x + 0.1 * y + 0.2 * z])
    are = np.stack([2e5 + 1e4 * x + 3e3 * y - 2e3 * z, 2.5e5 - 1e4 * x + 5e3 * z])
    mom = np.stack([100.0 * x - 30 * y, -50.0 + 20 * z, 10.0 + 40 * y])
    rho = ar.sum(axis=0)
    E = are.sum(axis=0) + 0.5 * (mom ** 2).sum(axis=0) / rho
    return np.concatenate([np.stack([a0, 1.0 - a0]), ar, are, mom, E[None]])


def test_linear_state_is_reproduced_on_stretched_axes():
    # Source on [-0.1, 1.1]^3 so that every target centre in [0, 1]^3 lies between source centres (no
    # clamping).  Tolerance 1e-12 relative: a few float64 roundings of O(1)-scaled values (eps 2.2e-16).
    src, dst = _grid((9, 7, 5), -0.1, 1.1), _grid((23, 17, 12), beta=(1.0, 2.5, 0.7))
    out = prolong.prolong_conserved(_linear_state(src), src, dst, NMAT, np.float64)
    exact = _linear_state(dst)
    scale = np.abs(exact).max(axis=(1, 2, 3), keepdims=True)
    assert out.shape == exact.shape
    per_var = (np.abs(out - exact) / scale).max(axis=(1, 2, 3))
    assert per_var.max() < 1e-12, per_var


def test_values_beyond_the_source_edge_centres_are_clamped():
    src = Grid((np.linspace(0.0, 1.0, 5),), "1d", halo=0)  # centres 0.125 ... 0.875
    i0, i1, t = prolong.axis_weights(src.centers(0), np.array([0.0, 0.1, 0.125, 0.5, 0.9, 1.0]))
    a = np.array([1.0, 2.0, 4.0, 8.0])
    v = a[i0] + t * (a[i1] - a[i0])
    np.testing.assert_array_equal(v, [1.0, 1.0, 1.0, 3.0, 8.0, 8.0])  # exact: t = 0 / 0.5 / 0 there


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_constant_state_stays_bitwise_constant(dtype):
    src, dst = _grid((6, 5, 4)), _grid((13, 11, 9), beta=(0.5, 3.0, 1.0))
    one = np.array([0.7, 0.3, 700.0, 0.36, 1.4e5, 7.5e4, 35.0, -12.5, 3.0, 0.0], dtype=dtype)
    one[-1] = one[4] + one[5] + dtype(0.5) * (one[6] ** 2 + one[7] ** 2 + one[8] ** 2) / (one[2] + one[3])
    q = np.broadcast_to(one[:, None, None, None], (10,) + src.interior_shape).astype(dtype)
    out = prolong.prolong_conserved(q, src, dst, NMAT, dtype)
    assert out.dtype == dtype
    np.testing.assert_array_equal(out, np.broadcast_to(one[:, None, None, None], out.shape))


def test_same_grid_is_an_exact_copy():
    g = _grid((8, 6, 5))
    rng = np.random.default_rng(3)
    q = _linear_state(g) * (1.0 + 0.05 * rng.random((10,) + g.interior_shape))
    q[1] = 1.0 - q[0]
    out = prolong.prolong_conserved(q, g, g, NMAT, np.float64)
    np.testing.assert_array_equal(out, q)


def test_interpolated_state_stays_physical():
    # A rough two-material state (random volume fractions in [0, 1], densities and energies spanning decades):
    # every target cell keeps 0 <= alpha <= 1, sum alpha = 1 (to 1e-15: a few roundings), positive partial
    # densities and internal energy E - K bounded by the source's.
    src, dst = _grid((7, 6, 5)), _grid((15, 13, 11), beta=(1.0, 2.5, 0.7))
    rng = np.random.default_rng(7)
    shape = src.interior_shape
    a0 = rng.random(shape)
    ar = np.stack([10 ** rng.uniform(-3, 3, shape), 10 ** rng.uniform(-3, 3, shape)])
    are = np.stack([10 ** rng.uniform(0, 6, shape), 10 ** rng.uniform(0, 6, shape)])
    mom = rng.normal(0.0, 100.0, (3,) + shape)
    rho = ar.sum(axis=0)
    k = 0.5 * (mom ** 2).sum(axis=0) / rho
    q = np.concatenate([np.stack([a0, 1.0 - a0]), ar, are, mom, (are.sum(axis=0) + k)[None]])
    out = prolong.prolong_conserved(q, src, dst, NMAT, np.float64)
    alpha = out[:2]
    assert alpha.min() >= 0.0 and alpha.max() <= 1.0
    assert np.abs(alpha.sum(axis=0) - 1.0).max() < 1e-15
    assert out[2:4].min() > 0.0
    rho_d = out[2:4].sum(axis=0)
    e_int = out[-1] - 0.5 * (out[6:9] ** 2).sum(axis=0) / rho_d
    src_e = q[-1] - k
    assert e_int.min() >= src_e.min() * (1 - 1e-12) and e_int.max() <= src_e.max() * (1 + 1e-12)


def test_mpi_pieces_are_joined():
    from gpucav.config import Case
    from gpucav import cases

    case = cases.build("fig08_submerged_jet", params=["cells_per_d=4", "half_width=4"])
    grid = Grid.from_axes(case.fluid.axes, case.fluid.geometry.value, halo=0)
    q = np.random.default_rng(1).random((5,) + grid.interior_shape)
    nx = grid.cells[0]
    pieces = [{"block_lo": np.array([0, 0]), "block_hi": np.array([nx // 2, grid.cells[1]]),
               "block_q": q[..., : nx // 2]},
              {"block_lo": np.array([nx // 2, 0]), "block_hi": np.array([nx, grid.cells[1]]),
               "block_q": q[..., nx // 2:]}]
    src = prolong.source_state({"fluid/block_pieces": pieces, "sim/t": np.array(1.0), "sim/step": np.array(3)},
                               Case.from_dict(case.to_dict()).fluid)
    np.testing.assert_array_equal(src.q, q)
    assert src.t == 1.0 and src.step == 3


def test_compatibility_errors_name_the_field():
    from gpucav import cases

    a = cases.build("fig08_submerged_jet", params=["cells_per_d=4", "half_width=4"]).fluid
    ga = Grid.from_axes(a.axes, a.geometry.value, halo=0)

    def refused(b, *needles):
        gb = Grid.from_axes(b.axes, b.geometry.value, halo=0)
        with pytest.raises(ConfigError) as e:
            prolong.check_compatible(b, a, ga, gb)
        for n in needles:
            assert n in str(e.value), str(e.value)

    refused(replace(a, materials=a.materials * 2), "fluid.materials", "1 materials", "this case 2")
    refused(cases.build("fig08_submerged_jet", params=["cells_per_d=4", "half_width=5"]).fluid,
            "fluid.axes[0]", "not covered")
    refused(cases.build("fig08_submerged_jet", params=["cells_per_d=4", "half_width=4", "free=true"]).fluid,
            "fluid.boundaries.y_hi", "far_field")
    refused(cases.build("fig08_submerged_jet", params=["cells_per_d=2", "half_width=4", "dim3=true"]).fluid,
            "fluid.geometry", "3d")
    refused(cases.build("fig08_submerged_jet", params=["cells_per_d=4", "half_width=4", "sound_speed=500"]).fluid,
            "fluid.materials[0]", "water_c500")
    refused(cases.build("fig08_submerged_jet", params=["cells_per_d=4", "half_width=4", "standoff=4"]).fluid,
            "fluid.axes[1]", "y_hi side (no_slip_wall)", "a different geometry")
    refused(replace(a, boundaries=replace(a.boundaries, inflow_radius=0.3e-3)), "fluid.boundaries.inflow_radius")
    # a finer grid of the same geometry and a smaller domain (its far-field side moved in) are fine
    for p in (["cells_per_d=8", "half_width=4"], ["cells_per_d=8", "half_width=3"]):
        b = cases.build("fig08_submerged_jet", params=p).fluid
        prolong.check_compatible(b, a, ga, Grid.from_axes(b.axes, b.geometry.value, halo=0))


# ---------------------------------------------------------------- end to end (small r-z jet, ~3 s a run)

JET = ["fig08_submerged_jet", "--device", "cpu", "--param", "half_width=4", "--param", "sound_speed=500",
       "--set", "output.vtk_frames=0", "--set", "output.plots=false", "--set", "output.samples=21"]


def _run(args):
    return main(["run", *args, "--no-progress"])


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    """A 4 cells/D r-z jet to 2 D / V0 with one checkpoint at 1 D / V0."""
    out = tmp_path_factory.mktemp("coarse") / "c4"
    assert _run([*JET, "--param", "cells_per_d=4", "--param", "t_flow=2", "--param", "average_after=1.5",
                 "--set", "output.checkpoints=1", "--out", str(out)]) == 0
    return out


def test_same_grid_init_from_equals_restart(coarse, tmp_path):
    # The same case from the same checkpoint by --restart and by --init-from: the fluid state (and the far-field
    # radiation memory) at t_end agree bit for bit (the interpolation onto the same grid is the identity);
    # wall maps and counters restart at the checkpoint's time under --init-from, so they are not compared.
    ckpt = coarse / "checkpoints" / "ckpt_0001.h5"
    args = [*JET, "--param", "cells_per_d=4", "--param", "t_flow=2", "--param", "average_after=1.5",
            "--set", "output.checkpoints=1"]
    assert _run([*args, "--out", str(tmp_path / "r"), "--restart", str(ckpt)]) == 0
    assert _run([*args, "--out", str(tmp_path / "i"), "--init-from", str(ckpt)]) == 0
    with h5py.File(tmp_path / "r" / "checkpoints" / "final.h5") as fr, \
            h5py.File(tmp_path / "i" / "checkpoints" / "final.h5") as fi:
        np.testing.assert_array_equal(fr["fluid/q"][()], fi["fluid/q"][()])
        mem = [k for k in fr["fluid"].keys() if k.startswith("ff_")]
        assert mem  # the far field's radiation memory is there and equal
        for k in mem:
            np.testing.assert_array_equal(fr[f"fluid/{k}"][()], fi[f"fluid/{k}"][()])
        assert float(fr["sim/t"][()]) == float(fi["sim/t"][()])
        with h5py.File(ckpt) as fc:
            assert int(fi["sim/step"][()]) == int(fr["sim/step"][()]) - int(fc["sim/step"][()])
    with h5py.File(tmp_path / "r" / "series.h5") as fr, h5py.File(tmp_path / "i" / "series.h5") as fi:
        # the restart's series holds the earlier samples too; the samples after the checkpoint agree
        tr, ti = fr["t"][()], fi["t"][()]
        np.testing.assert_array_equal(tr[-len(ti):], ti)
        np.testing.assert_array_equal(fr["fluid_p_max"][-len(ti):], fi["fluid_p_max"][()])


def test_coarse_to_fine_chain_starts_at_the_checkpoint_time(coarse, tmp_path):
    final = coarse / "checkpoints" / "final.h5"
    with h5py.File(final) as f:
        t0 = float(f["sim/t"][()])
    out = tmp_path / "c8"
    assert _run([*JET, "--param", "cells_per_d=8", "--param", "t_flow=2.5", "--param", "average_after=2.2",
                 "--out", str(out), "--init-from", str(final)]) == 0
    run = json.loads((out / "case.json").read_text())["run"]
    assert run["init_from"]["t"] == t0 and run["init_from"]["cells"] == [16, 20]
    # the nozzle's theta follows the cells per D (3 cells): allowed, with the water-hammer warning recorded
    assert any(w.startswith("fluid.boundaries.nozzle.theta") for w in run["init_from"]["warnings"])
    assert run["t_start"] == t0 and run["t_stop"] == pytest.approx(2.5 * 5e-6, rel=1e-12)
    with h5py.File(out / "series.h5") as f:
        t = f["t"][()]
        assert t[0] > t0 and np.all(np.diff(t) > 0) and np.isfinite(f["fluid_p_max"][()]).all()
    with h5py.File(out / "checkpoints" / "final.h5") as f:
        assert f["fluid/q"].shape[1:] == (1, 40 + 4, 32 + 4)  # 8 cells/D: (z, r) = 40 x 32 cells + halos
    s = json.loads((out / "summary.json").read_text())
    assert s["steps"]["value"] > 0 and s["wall_shear_r2D"]["value"] is not None


def _bad(capsys, args, *needles):
    code = main(["run", *args, "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2, err
    for n in needles:
        assert n in err, err


def test_bad_init_from_exits_2_and_writes_nothing(coarse, tmp_path, capsys):
    final = str(coarse / "checkpoints" / "final.h5")
    out = tmp_path / "never"
    fine = [*JET, "--param", "cells_per_d=8", "--param", "t_flow=3", "--out", str(out)]
    _bad(capsys, [*fine, "--init-from", str(tmp_path / "x.h5")], "--init-from", "no such checkpoint")
    _bad(capsys, [*fine, "--init-from", final, "--restart", final], "--init-from", "--restart")
    _bad(capsys, [*JET, "--param", "cells_per_d=8", "--param", "t_flow=2", "--out", str(out), "--init-from", final],
         "time.t_end", "not later")
    _bad(capsys, [*fine, "--param", "half_width=5", "--init-from", final], "fluid.axes[0]", "not covered")
    _bad(capsys, [*fine, "--param", "free=true", "--init-from", final], "fluid.boundaries.y_hi")
    _bad(capsys, ["fig08_submerged_jet", "--device", "cpu", "--param", "dim3=true", "--param", "cells_per_d=2",
                  "--param", "half_width=4", "--param", "sound_speed=500", "--out", str(out), "--init-from", final],
         "fluid.geometry")
    _bad(capsys, ["nuclei_single_bubble", "--device", "cpu", "--out", str(out), "--init-from", final],
         "--init-from", "nuclei")
    not_ckpt = tmp_path / "plain.h5"
    with h5py.File(not_ckpt, "w") as f:
        f["x"] = 1.0
    _bad(capsys, [*fine, "--init-from", str(not_ckpt)], "--init-from", "cannot read")
    assert not out.exists()
