"""The block-reduced time-step limits (kernels/fluid/diagnostics.py max_signal_rate, viscous.py max_viscous_rate,
step-fast) against the b61c743 kernels of one atomic_max per cell (tools/step_stored_kernels.py), on the CPU
(blocks of one cell) and, marked gpu, on CUDA (blocks of 256: the tile_max and the partial last block).

A maximum is exact, so the two must agree bit for bit; the check would pass vacuously if the flat cell index
missed the cell that holds the maximum, so a spike in the velocity (signal rate) and in the viscosity (viscous
rate) is put in turn at the first, the last and a few random interior cells of a 12 x 10 x 8 grid (unequal
extents: an i/j/k mix-up of the flat index would move the spike or drop it), and each time the rate must be the
spike's own value (computed on the host) as well as the stored kernel's.
"""
from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import warp as wp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import step_stored_kernels  # noqa: E402
from gpucav import cases  # noqa: E402
from gpucav.fluid.solver import FluidSolver  # noqa: E402
from gpucav.kernels.fluid import kernels_for  # noqa: E402
from gpucav.simulation import build_simulation  # noqa: E402
from gpucav.device import select  # noqa: E402


def _check_rates(precision: str, kind: str) -> None:
    """The spike checks of the module docstring on device ``kind`` ('cpu' or 'cuda')."""
    sets = {"fluid.axes.0.cells": "12", "fluid.axes.1.cells": "10", "fluid.axes.2.cells": "8",
            "precision": precision, "fluid.viscous": "true", "fluid.materials.0.viscosity": "1e-3",
            "fluid.materials.1.viscosity": "1.8e-5", "output.vtk_frames": "0", "output.checkpoints": "0"}
    sim = build_simulation(cases.build("rayleigh_collapse_compressible_3d", sets, []), select(kind))
    sv = next(m.solver for m in sim.modules if isinstance(getattr(m, "solver", None), FluidSolver))
    state = next(m.state for m in sim.modules if getattr(m, "solver", None) is sv)
    assert sv.nmat == 2 and sv.viscous
    sv.update_primitives(state.q, 0.0)
    g, real = sv.grid, sv.real
    ns = SimpleNamespace(cell_rho_c=kernels_for(real).cell_rho_c, N=sv.nmat, D=sv.dim,
                         module=f"gpucav_test_step_rates_{precision}_{kind}")
    step_stored_kernels.build_signal(real, ns)
    step_stored_kernels.build_viscous(real, ns)
    dev = sv.device
    old_sig, old_nu = wp.zeros(1, dtype=real, device=dev), wp.zeros(1, dtype=real, device=dev)
    base = sv.w.numpy().copy()
    n, hx, hy, hz = sv.nmat, *g.halos
    nk, nj, ni = g.interior_shape
    visc = sv.visc.numpy()
    rng = np.random.default_rng(3)
    spots = [(0, 0, 0), (nk - 1, nj - 1, ni - 1)] + [tuple(int(rng.integers(0, s)) for s in (nk, nj, ni))
                                                   for _ in range(3)]
    xf, yf, zf = (f.numpy() for f in sv.faces)
    for (kk, jj, ii), kind in [(spot, kind) for spot in spots for kind in ("signal", "viscous")]:
        w = base.copy()
        k, j, i = kk + hz, jj + hy, ii + hx
        if kind == "signal":
            w[2 * n:2 * n + 3, k, j, i] += 1.0e5  # |u| >> c: this cell's signal rate is the largest
        else:  # pure material 0 (water, mu 1e-3) at a tiny density: this cell's nu / dx^2 is the largest
            w[0, k, j, i], w[1, k, j, i], w[n, k, j, i] = 1.0, 0.0, 1.0e-3
        sv.w.assign(w.astype(sv.np_real))
        sv._signal_rates()
        old_sig.zero_()
        old_nu.zero_()
        wp.launch(ns.max_signal_rate, dim=g.interior_shape, device=dev,
                  inputs=[sv.w, sv.mat, sv.nmat, sv.dim, *sv.faces, *g.halos], outputs=[old_sig])
        wp.launch(ns.max_viscous_rate, dim=g.interior_shape, device=dev,
                  inputs=[sv.w, sv.visc, *sv.faces, *g.halos], outputs=[old_nu])
        new_sig, new_nu = sv._rate.numpy()[0], sv._nu_rate.numpy()[0]
        where = (kk, jj, ii, kind)
        assert new_sig.tobytes() == old_sig.numpy()[0].tobytes(), where
        assert new_nu.tobytes() == old_nu.numpy()[0].tobytes(), where
        # the spike's own rate, on the host: only that the maximum is this cell's (the bitwise checks above are
        # the exact ones)
        dx = min(xf[i + 1] - xf[i], yf[j + 1] - yf[j], zf[k + 1] - zf[k])
        wc = sv.w.numpy()[:, k, j, i].astype(np.float64)
        if kind == "signal":  # c (< 2e3 m/s) << |u| ~ 1.7e5 m/s: the rate lies between |u| / dx and 1.1 |u| / dx
            u = np.linalg.norm(wc[2 * n:2 * n + 3])
            assert u / dx <= new_sig <= 1.1 * u / dx, where
        else:  # nu / dx^2 of this cell; 1e-5: float32 rounding of three operations
            assert new_nu == pytest.approx(visc[0] / wc[n] / dx ** 2, rel=1e-5), where


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_block_max_rates_equal_per_cell_atomics(precision):
    _check_rates(precision, "cpu")


@pytest.mark.gpu
def test_block_max_rates_equal_per_cell_atomics_on_cuda():
    """The same on CUDA, where the blocks are 256 cells wide (on the CPU they are one cell, so only this test
    exercises the block's tile_max, the flat index across blocks and the partial last block: 960 cells = 3
    blocks + 192).  Bitwise against the per-cell atomics as on the CPU (both evaluate the same per-cell
    expression; tools/step_kernel_bench.py requires the same on the jet's grid).  float32 only: the block logic
    does not depend on the precision, and gpu_campaign.sh X has built this case's float32 modules just before
    (step_bench97), so the test adds no CUDA compile to its 240 s step."""
    _check_rates("float32", "cuda")
