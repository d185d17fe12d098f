"""The source kernel that reads only the last deposit's near cells (kernels/nuclei/projection.py
add_mixture_sources_near; NucleiSolver.source while ``_field_clean``) gives bitwise what the full-grid kernel gives.

Outside the deposit's mask the field is +0 in every row, so the full source adds +-0 or +0 to each rhs entry there
(a no-op except on -0, where the near kernel runs the full terms).  Set-up as tests/test_nuclei_deposit_near.py: a
small walled grid, nuclei in a corner, a few coupled steps, so that the mask has cells on both sides.  Checked:
(1) one source call on an rhs with -0, +0 and non-zero entries on both sides of the mask, at tau = 0 and tau > 0;
(2) coupled runs with the near kernel on and off stay bitwise equal (fluid q, nuclei R and dt) step for step.
(A near-cell variant of max_dt's step-rate maxima was removed: no gain on the CPU or on an H200.)"""
from __future__ import annotations

import dataclasses

import numpy as np
import warp as wp

from gpucav.benches.nuclei import advance_coupled, bench_case
from gpucav.fluid.adapter import make_module as make_fluid
from gpucav.fluid.options import Boundary, BoundaryConfig
from gpucav.nuclei.adapter import make_module as make_nuclei

N, COUNT = 16, 60


def corner_case():
    case = bench_case(N, COUNT)
    L = case.fluid.axes[0].hi
    w = Boundary.WALL
    region = dataclasses.replace(case.nuclei.regions[0], lo=(0.0, 0.0, 0.55 * L), hi=(0.35 * L, 0.3 * L, L))
    return dataclasses.replace(
        case, fluid=dataclasses.replace(case.fluid, boundaries=BoundaryConfig(x_lo=w, x_hi=w, y_lo=w, y_hi=w,
                                                                               z_lo=w, z_hi=w)),
        nuclei=dataclasses.replace(case.nuclei, regions=(region,)))


def coupled(case):
    fl = make_fluid(case, "cpu")
    nu = make_nuclei(case, "cpu")
    nu.couple(fl)
    return fl, nu


def test_near_source_bitwise_equal_full():
    fl, nu = coupled(corner_case())
    s, t = nu.solver, 0.0
    for _ in range(3):
        t += advance_coupled(fl, nu, t)
    assert s._field_clean
    mask = s._near[0].numpy()
    field = s.field.numpy()
    assert 0 < int(mask.sum()) < mask.size and np.abs(field[1]).max() > 0
    assert np.all(field[:, mask == 0] == 0.0)
    v, q = nu.view, fl.state.q
    n = v.nmat
    # an rhs with every kind of entry: non-zero, +0 and -0, in near and far cells; -0 in one row the sources add
    # to per far cell (so the near kernel must take the full path there), and -0 in row 0, which they leave alone
    rng = np.random.default_rng(3)
    base = rng.standard_normal((v.nvar,) + tuple(q.shape[1:])).astype(q.numpy().dtype)
    h = s.grid.halos
    inner = base[:, h[2]:h[2] + N, h[1]:h[1] + N, h[0]:h[0] + N]
    far = np.argwhere(mask == 0)
    near = np.argwhere(mask != 0)
    assert len(far) > 20 and len(near) > 20
    for r, (k, j, i) in enumerate(far[:: max(len(far) // 20, 1)]):
        inner[:, k, j, i] = 0.0
        inner[n + r % (2 * n + 4), k, j, i] = -0.0
    for k, j, i in far[1::7]:
        inner[0, k, j, i] = -0.0
    for r, (k, j, i) in enumerate(near[::5]):
        inner[n + r % (2 * n + 4), k, j, i] = -0.0 if r % 2 else 0.0
    assert np.signbit(inner[n:3 * n + 4][:, mask == 0][inner[n:3 * n + 4][:, mask == 0] == 0]).any()
    for tau in (0.0, 0.37 * t):
        out = []
        for on in (False, True):
            s.near_kernels = on
            rhs = wp.array(base, dtype=v.real, device="cpu")
            s.source(v, q, v.w, s.t_field + tau, rhs)
            out.append(rhs.numpy())
        full, mine = out
        assert not np.array_equal(full, base)  # the sources did add something
        assert full.tobytes() == mine.tobytes(), tau
        # and the -0 entries of far cells became +0 in both (the full terms ran there)
        fi = full[:, h[2]:h[2] + N, h[1]:h[1] + N, h[0]:h[0] + N]
        k, j, i = far[0]
        assert fi[n, k, j, i] == 0.0 and not np.signbit(fi[n, k, j, i])
    s.near_kernels = True
    # a loaded field (a restart) has no mask: the full kernels until the next deposit
    s.assign_field(field)
    assert s._near_mask() is None


def test_coupled_steps_bitwise_with_and_without_near_kernels():
    runs = []
    for on in (False, True):
        fl, nu = coupled(corner_case())
        nu.solver.near_kernels = on
        t, dts = 0.0, []
        for _ in range(4):
            dts.append(advance_coupled(fl, nu, t))
            t += dts[-1]
        runs.append((dts, fl.state.q.numpy(), nu.solver.R.numpy(), nu.solver.field.numpy()))
    (d0, q0, r0, f0), (d1, q1, r1, f1) = runs
    assert d0 == d1
    assert q0.tobytes() == q1.tobytes() and r0.tobytes() == r1.tobytes() and f0.tobytes() == f1.tobytes()
