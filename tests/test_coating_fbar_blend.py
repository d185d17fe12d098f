"""coating.fbar_blend: the optional stabilisation of F-bar's volume (checkerboard) mode (CPU, float64).

With F-bar the pressure is K ln J_bar, J_bar = J smoothed through the grid, so a particle J that alternates
from cell to cell leaves J_bar, and the pressure, unchanged: nothing pushes it back (the fig32 blow-up at
2.5 um MPM cells, /work/notes/fig32-blowup.md).  fbar_blend = theta uses
ln J_used = (1 - theta) ln J_bar + theta ln J, which gives that mode a stiffness theta K while smooth modes
(J = J_bar) keep K.  Default 0: plain F-bar, the same code path as before (the coating goldens check it).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from gpucav.config import Case, OutputConfig, TimeConfig
from gpucav.coating.options import (Bottom, CoatingConfig, Geometry, LoadConfig, MaterialConfig, MaterialModel,
                                    Preset, Side)


def _case(coating):
    return Case(name="t", time=TimeConfig(t_end=1e-7), output=OutputConfig(samples=2, checkpoints=0),
                coating=coating)


def test_fbar_blend_validated(capsys, tmp_path):
    """A value outside [0, 1], NaN, or a blend without F-bar is a config problem naming coating.fbar_blend,
    and the CLI exits 2 on it (the machinery that checks every coating field)."""
    assert _case(CoatingConfig(fbar_blend=0.05)).validate() == []
    assert _case(CoatingConfig(fbar_blend=0.0, fbar=False)).validate() == []
    for bad in (-0.1, 1.5, math.nan):
        msgs = _case(CoatingConfig(fbar_blend=bad)).validate()
        assert any(m.startswith("coating.fbar_blend:") for m in msgs), (bad, msgs)
    msgs = _case(CoatingConfig(fbar_blend=0.1, fbar=False)).validate()
    assert any(m.startswith("coating.fbar_blend:") and "fbar = true" in m for m in msgs), msgs
    from gpucav.cli import main

    out = tmp_path / "never"
    code = main(["run", "coating_p_wave", "--device", "cpu", "--out", str(out), "--no-progress",
                 "--set", "coating.fbar_blend=2"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "coating.fbar_blend" in err, err
    assert not out.exists()


def _kicked_block(cpu_device, theta, fbar=True):
    """A 40 um VS block (K/G ~ 1200, yield 43 kPa), 8 cells, slip sides and bottom, no load, given a
    checkerboard of the grid velocity v = 5 (-1)^(i+j) (1, 1) m/s for one step: the gathered C_p leave
    a cell-scale checkerboard of the particle J (std ln J ~ 6e-4) that J_bar barely sees."""
    from gpucav.coating.solver import CoatingMPM
    import gpucav.kernels.coating.mpm as K

    cfg = CoatingConfig(geometry=Geometry.PLANAR, thickness=40e-6, width=40e-6, cells_across=8, side=Side.SLIP,
                        bottom=Bottom.SLIP, fbar=fbar, fbar_blend=theta,
                        material=MaterialConfig(model=MaterialModel.JOHNSON_COOK, preset=Preset.VS),
                        load=LoadConfig(amplitude=0.0))
    s = CoatingMPM(cfg, cpu_device)
    dt = s.stable_dt()
    gv = s.gv.to_numpy()
    ii, jj = np.meshgrid(np.arange(gv.shape[0]), np.arange(gv.shape[1]), indexing="ij")
    gv[...] = (5.0 * np.where((ii + jj) % 2 == 0, 1.0, -1.0))[..., None]
    s.gv.from_numpy(gv)
    K.g2p(s.x, s.x0, s.v, s.C, s.F, s.be, s.J, s.state, s.gv, s.prm, s.ipm, s.vmax, dt, s.dim, s.axisym,
          s._unroll)
    x0 = s.x0.to_numpy()
    inner = ((x0 > 3 * s.dx) & (x0 < np.array([s.width, s.thickness]) - 3 * s.dx)).all(axis=1)
    return s, dt, inner


def _std_lnj(s, inner):
    return float(np.log(s.J.to_numpy()[inner]).std())


@pytest.mark.parametrize("theta", [0.0, 0.05])
def test_checkerboard_mode_damped_only_with_blend(cpu_device, theta):
    """The J checkerboard after the kick: plain F-bar keeps it (measured std ln J 0.597e-3 at step 100,
    0.579e-3 at step 600: -3 %), fbar_blend = 0.05 damps it (0.519e-3 -> 0.241e-3: -54 %; the e-folding
    is ~640 sub-steps = ~190 dx / c_p, and scales as 1 / theta: 0.01 gave ~2700).  Bounds: off keeps > 90 %
    of it, on keeps < 60 %: both ~10 % or more away from the measured value, on a deterministic CPU run."""
    s, dt, inner = _kicked_block(cpu_device, theta)
    for _ in range(100):
        s.substep(dt, 0.0)
    a100 = _std_lnj(s, inner)
    assert a100 > 4e-4  # the kick made the mode (measured 5.2-6.0e-4)
    for _ in range(500):
        s.substep(dt, 0.0)
    kept = _std_lnj(s, inner) / a100
    if theta == 0.0:
        assert kept > 0.9, kept
    else:
        assert kept < 0.6, kept


def test_blend_one_is_no_fbar(cpu_device):
    """theta = 1 is the particle's own J: the kicked block must follow the fbar = false run up to rounding
    (exp(ln J) against J).  Tolerance 1e-12 m on the positions of a 40 um block (2.5e-8 of it) and 1e-10 on
    J over 200 steps; measured 0 for both (exp(ln J) gave J back exactly here, also in 3D)."""
    a, dt, _ = _kicked_block(cpu_device, 1.0)
    b, _, _ = _kicked_block(cpu_device, 0.0, fbar=False)
    for _ in range(200):
        a.substep(dt, 0.0)
        b.substep(dt, 0.0)
    assert np.max(np.abs(a.x.to_numpy() - b.x.to_numpy())) < 1e-12
    assert np.max(np.abs(a.J.to_numpy() - b.J.to_numpy())) < 1e-10
