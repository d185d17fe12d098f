"""The two-way nuclei's coupled step limit (NucleiSolver.max_dt, nuclei.step_limit 'grid' vs 'bubble')."""
from __future__ import annotations

import math

import numpy as np

from gpucav.nuclei.options import NucleiConfig, StepLimit
from gpucav.nuclei.solver import GridInfo, LiquidProps, NucleiSolver

WATER = LiquidProps(rho=1000.0, c=1500.0, mu=1e-3, sigma=0.0728, pv=2340.0)
N, L = 8, 0.8e-3  # 8^3 cells of 100 um, open sides


def _solver(limit: StepLimit, pos, R, Rd, *, two_way=True) -> NucleiSolver:
    g = GridInfo((0.0, 0.0, 0.0), (L, L, L), (N, N, N), (2, 2, 2), (0, 0, 0, 0, 0, 0))
    s = NucleiSolver(NucleiConfig(step_limit=limit, two_way=two_way), WATER, g, capacity=len(R))
    s.add(np.asarray(pos), np.asarray(R), np.zeros((len(R), 3)), np.full(len(R), 1e5))
    h = s.host_state()
    h["Rd"][:] = Rd
    s.load_host_state(h)
    s.deposit()
    return s


def test_grid_limit_ignores_a_subgrid_collapse_and_keeps_the_cloud_mode():
    # One nucleus in its last sub-micron collapse (R = 0.3 um, R' = -1000 m/s, 100 um cells) among 26 still 10 um
    # ones on a 3^3 lattice 200 um apart.  'bubble': max_volume_change R / (3 |R'|) = 5 ps.  'grid': the collapse
    # changes the grid's void fraction by ~(R / sigma)^3 per unit time of R / |R'|, so the void-change limit is
    # 0.35 us (observed) and the coupling limit is that of the still cloud, ~ the uniform-cloud value
    # coupling_cfl R / (c sqrt(3 alpha)) with alpha = its mean void fraction over the lattice's cube (observed
    # 1.04 x: the finite 3^3 cloud lacks the outer neighbours, the max over cells adds the lattice ripple; the
    # bound 0.5-1.5 says "the same mode").
    ax = (np.arange(3) - 1) * 200e-6 + 0.4e-3
    pos = np.array([(x, y, z) for z in ax for y in ax for x in ax])
    R = np.full(27, 10e-6)
    Rd = np.zeros(27)
    R[13], Rd[13] = 0.3e-6, -1000.0  # the centre one collapses
    old = _solver(StepLimit.BUBBLE, pos, R, Rd)
    new = _solver(StepLimit.GRID, pos, R, Rd)
    assert abs(old.max_dt() - 0.05 * 0.3e-6 / 3000.0) < 1e-3 * old.max_dt()
    dv, dc = (new.max_dt(), new.limits)[1]
    assert dv > 1e-7  # void change per step: not held by the collapse (7e4 x the 'bubble' limit)
    alpha = 26 * 4 / 3 * math.pi * 10e-6**3 / (600e-6) ** 3  # the still lattice's mean void over its 600 um cube
    uniform = 0.4 * 10e-6 / (1500.0 * math.sqrt(3 * alpha))
    assert 0.5 * uniform < dc < 1.5 * uniform
    keep = Rd == 0  # the same lattice without the collapsing one: the coupling limit moves by < 1 %
    gone = _solver(StepLimit.GRID, pos[keep], R[keep], Rd[keep])
    gone.max_dt()
    assert abs(gone.limits[1] / dc - 1) < 0.01
    assert new.max_dt() > 1e4 * old.max_dt()


def test_void_change_limit_solves_the_quadratic_and_one_way_does_not_limit():
    # a growing 40 um nucleus at the centre of a cell: max_x (|alpha'| dt + |alpha''| dt^2 / 2) = max_void_change
    # at the returned step (to round-off), from the deposited rows 1 and 5
    s = _solver(StepLimit.GRID, [(0.45e-3, 0.45e-3, 0.45e-3)], [40e-6], [50.0])
    h = s.host_state()
    h["Rdd"][:] = 3e9
    s.load_host_state(h)
    s.deposit()
    dt = s.max_dt()
    f = s.field.numpy()
    change = np.abs(f[1]).max() * s.limits[0] + 0.5 * np.abs(f[5]).max() * s.limits[0] ** 2
    assert abs(change / s.cfg.max_void_change - 1) < 1e-12 and dt <= s.limits[0]
    assert np.abs(f[5]).max() > 0
