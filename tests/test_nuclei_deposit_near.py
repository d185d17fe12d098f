"""The deposit's near-cell mask (kernels/nuclei/projection.py deposit_gather_near, NucleiSolver.deposit) leaves
the deposited field bitwise as the full gather (deposit_gather) makes it.

The mask skips the (2 reach + 1)^3 cell lookups of every cell with no nucleus homed in its +-reach box (the
fixed, grid-sized cost of the deposit: on the bench's 256^3 grid ~30 ms a step on an H100).  Set-up: a 20^3
grid, wall sides (the folded images), nuclei in one corner and near a face, moved and grown by a few coupled
steps, so the field has cells inside, at the edge of and far outside the nuclei's reach."""
from __future__ import annotations

import dataclasses

import numpy as np
import warp as wp

from gpucav.benches.nuclei import advance_coupled, bench_case
from gpucav.fluid.adapter import make_module as make_fluid
from gpucav.fluid.options import Boundary, BoundaryConfig
from gpucav.nuclei.adapter import make_module as make_nuclei


def test_near_mask_gather_bitwise_equals_full_gather():
    case = bench_case(20, 60)
    L = case.fluid.axes[0].hi
    w = Boundary.WALL
    region = dataclasses.replace(case.nuclei.regions[0], lo=(0.0, 0.0, 0.6 * L), hi=(0.3 * L, 0.25 * L, L))
    case = dataclasses.replace(
        case, fluid=dataclasses.replace(case.fluid, boundaries=BoundaryConfig(x_lo=w, x_hi=w, y_lo=w, y_hi=w,
                                                                               z_lo=w, z_hi=w)),
        nuclei=dataclasses.replace(case.nuclei, regions=(region,)))
    fl = make_fluid(case, "cpu")
    nu = make_nuclei(case, "cpu")
    nu.couple(fl)
    s, t = nu.solver, 0.0
    for _ in range(3):
        t += advance_coupled(fl, nu, t)
    near = s.field.numpy().copy()
    full = wp.zeros_like(s.field)
    full.fill_(7.0)  # every cell must be written
    nx, ny, nz = s.grid.cells
    wp.launch(s.k.deposit_gather, dim=(nz, ny, nx), device=s.device,
              inputs=[s.start, s.end, s.gather_rows, s._dx, s._n, int(s.maxima.numpy()[0])], outputs=[full])
    full = full.numpy()
    mask = s._near[0].numpy()
    # the set-up has cells on both sides of the mask, and non-zero field in the masked part
    assert 0 < int(mask.sum()) < mask.size
    assert np.abs(near[0]).max() > 0 and np.all(near[:, mask == 0] == 0.0)
    # bitwise: the same bytes (so also the signs of zeros)
    assert near.tobytes() == full.tobytes()
    # the sample in home-cell thread order (sample_fluid_sorted, as NucleiSolver.sample launches it: its prepare and
    # sort) gives every nucleus bitwise what sample_fluid does
    nu.sample_fluid(fl)
    v = nu.view
    names = ("p_new", "u_s", "gp_s", "om_s", "a_s")
    args = [s.field, s._diffs, s.pos, s.active, s.sigma, s.home, s.znorm, 2 * v.nmat + 3, 2 * v.nmat, s._lo, s._dx, s._n, s._h,
            int(s.cfg.max_stencil)]
    ref = [wp.zeros_like(getattr(s, a)) for a in names]
    mine = [wp.zeros_like(getattr(s, a)) for a in names]
    wp.launch(s.k.sample_fluid, dim=s.capacity, device=s.device, inputs=[v.w] + args, outputs=ref)
    wp.launch(s.k.sample_fluid_sorted, dim=s.capacity, device=s.device, inputs=[s.order, v.w] + args, outputs=mine)
    assert not np.all(np.diff(s.order.numpy()[: s.used]) == 1)  # the threads did run in another order
    assert np.abs(ref[0].numpy()).max() > 0
    for a, x, y in zip(names, mine, ref):
        assert x.numpy().tobytes() == y.numpy().tobytes(), a
