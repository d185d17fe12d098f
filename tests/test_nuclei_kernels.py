"""Nuclei kernels on a frozen fluid field: rise velocity (eq. 16-17), exact deposit, bitwise repeat."""
from __future__ import annotations

import numpy as np
import pytest
import warp as wp
from scipy.optimize import brentq

from gpucav.nuclei.options import NucleiConfig
from gpucav.nuclei.solver import GridInfo, LiquidProps, NucleiSolver

WATER = LiquidProps(rho=1000.0, c=1500.0, mu=1e-3, sigma=0.0728, pv=2340.0)


def _still_water(n, h=2, p=1e5):
    """Primitives of one material at rest (gpucav.kernels.fluid layout, 3D): alpha, rho, u, v, w, p."""
    w = np.zeros((6, n + 2 * h, n + 2 * h, n + 2 * h))
    w[0], w[1], w[5] = 1.0, 1000.0, p
    return wp.array(w, dtype=wp.float64, device="cpu")


def test_rise_velocity_matches_eq17_terminal_velocity():
    # One-way R = 100 um bubble released at rest in still water; buoyancy -2 g written explicitly (the fluid has
    # no hydrostatic gradient).  Terminal speed from eq. 17: (3/4) C_D / R w^2 = 2 g, solved with brentq.
    # After 10 ms (~12 relaxation times rho R^2 / (9 mu) (1 + ...)^-1) the transient is below 1e-5; the
    # sub-steps run at rtol 1e-6, so 2 % (the bound) leaves ample margin; observed ~1e-6.
    n = 8
    g = GridInfo((0, 0, 0), (0.08, 0.08, 0.08), (n, n, n), (2, 2, 2), (0,) * 6)
    s = NucleiSolver(NucleiConfig(two_way=False, lift_coefficient=0.0), WATER, g, capacity=1)
    R = 100e-6
    s.add(np.array([[0.04, 0.04, 0.01]]), np.array([R]), np.zeros((1, 3)), np.array([1e5]))
    w = _still_water(n)
    t, dt = 0.0, 1e-4
    for _ in range(100):
        s.sample(w, 1)
        s.step(t, dt)
        t += dt
    mu, rho, gr = 1e-3, 1000.0, 9.81

    def balance(u):
        re = 2 * rho * R * u / mu
        cd = 24 / re * (1 + 0.197 * re**0.63 + 2.6e-4 * re**1.38)
        return 0.75 * cd / R * u * u - 2 * gr

    u_t = brentq(balance, 1e-6, 1.0, xtol=1e-14)
    u_stokes = 2 * rho * gr * R**2 / (9 * mu)  # creeping flow with C_D = 24/Re
    v = s.vel.numpy()[0]
    assert abs(v[2] - u_t) / u_t < 0.02, (v, u_t)
    assert abs(v[0]) + abs(v[1]) < 1e-12
    assert 0.6 < u_t / u_stokes < 0.8  # Re_b ~ 3: eq. 17 sits at ~0.71 of the creeping-flow speed
    assert abs(s.R.numpy()[0] - R) / R < 1e-3  # in equilibrium at the sampled pressure: R stays put


def _solver(seed=3, count=60, n=10):
    # symmetry on x_lo and y_lo, a wall on z_lo, open elsewhere: nuclei near the mirrors fold their stencils
    g = GridInfo((0, 0, 0), (1e-3,) * 3, (n, n, n), (2, 2, 2), (2, 0, 2, 0, 1, 0))
    s = NucleiSolver(NucleiConfig(kernel_width=1.5), WATER, g, capacity=count + 2)
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0.0, 1e-3, (count, 3))
    pos[:3] = [[0.0, 0.0, 0.5e-3], [0.0, 0.3e-3, 0.2e-3], [0.05e-3, 0.05e-3, 0.05e-3]]  # on planes / in a corner
    R0 = rng.uniform(5e-6, 150e-6, count)  # up to 1.5 dx: sigma follows R for the big ones
    s.add(pos, R0, np.zeros((count, 3)), np.full(count, 1e5))
    rd = s.Rd.numpy()
    rd[:count] = rng.normal(0.0, 10.0, count)
    s.Rd.assign(rd)
    return s, g, R0


def test_deposit_is_exact_and_repeats_bitwise():
    # sum over cells of alpha * cell volume = sum of share * 4/3 pi R^3 (shares 1/2 or 1/4 on the symmetry
    # planes): exact up to round-off (1e-12 relative: ~1e3 products and sums in float64), and the same for the
    # volume rate; two independent solvers give bitwise-equal fields.
    s, g, R0 = _solver()
    s.deposit()
    cv = np.prod(g.dx)
    f = s.field.numpy()
    share = s.share.numpy()[:len(R0)]
    V = (share * 4.0 / 3.0 * np.pi * R0**3).sum()
    Q = (share * 4.0 * np.pi * R0**2 * s.Rd.numpy()[:len(R0)]).sum()
    assert abs(f[0].sum() * cv - V) / V < 1e-12
    assert abs(f[1].sum() * cv - Q) / np.abs(share * 4 * np.pi * R0**2 * s.Rd.numpy()[:len(R0)]).sum() < 1e-12
    assert sorted(share[:2]) == [0.25, 0.5]
    # the radius density (row 6, the step limit's) deposits share^(1/3) R per nucleus (its volume's radius)
    assert abs(f[6].sum() * cv - (share ** (1 / 3) * R0).sum()) / R0.sum() < 1e-12
    s2, _, _ = _solver()
    s2.deposit()
    assert np.array_equal(f, s2.field.numpy())


def test_sampling_inverts_deposit_weights_on_uniform_field():
    # Weights sum to one, so a uniform pressure is sampled exactly (1e-13 relative), folded stencils included;
    # the velocity of still water is zero.
    s, g, R0 = _solver(count=20, n=8)
    s.sample(_still_water(8, p=2.5e5), 1)
    p = s.p_new.numpy()[:20]  # sample(dt = 0): the lagged self-correction has not started, p_enc = the average
    assert np.max(np.abs(p - 2.5e5)) < 1e-12 * 2.5e5
    assert np.abs(s.u_s.numpy()[:20]).max() == 0.0


def test_nucleus_added_after_the_sample_sees_its_equilibrium_pressure():
    # Inflow injection adds nuclei between the fluid sample and the nuclei step.  Until its first sample a new
    # nucleus must see its equilibrium pressure (p_old = p_new = p_eq) and move with the liquid (u_s = its own
    # velocity), not p_enc = 0 and a still liquid; the nuclei sampled before keep their samples.
    n = 6
    g = GridInfo((0, 0, 0), (0.06, 0.06, 0.06), (n, n, n), (2, 2, 2), (0,) * 6)
    s = NucleiSolver(NucleiConfig(two_way=False), WATER, g, capacity=3)
    s.add(np.array([[0.03, 0.03, 0.03]]), np.array([10e-6]), np.zeros((1, 3)), np.array([1e5]))
    s.sample(_still_water(n, p=2e5), 1)
    s.add(np.array([[0.01, 0.02, 0.03], [0.04, 0.02, 0.03]]), np.array([5e-6, 6e-6]),
          np.array([[0.0, 0.0, 3.0], [0.0, 0.0, 3.0]]), np.array([1.5e6, 1.5e6]))
    for arr in (s.p_new.numpy(), s.p_old.numpy()):
        assert np.array_equal(arr[1:], [1.5e6, 1.5e6]) and abs(arr[0] / 2e5 - 1) < 1e-12  # the sampled one kept
    assert np.array_equal(s.u_s.numpy()[1:], [[0.0, 0.0, 3.0]] * 2) and np.array_equal(s.u_s.numpy()[0], [0.0, 0.0, 0.0])


def test_stencil_half_width_is_ceil_of_three_sigma_over_dx_without_round_off():
    # issue 11's stencil +-ceil(3 sigma / dx): on the bench's cubic cells dx_ref = (dx^3)^(1/3) is dx (1 + ~1e-15),
    # so sigma = dx sat a hair above dx and ceil gave 4 (9^3 stencils instead of 7^3); prepare_nuclei's
    # half-width takes the ratio 1e-12 low.  Expected exactly: kernel_width 1 -> 3, 1.5 -> ceil(4.5) = 5,
    # a nucleus of R = 1.2 dx at width 1 -> ceil(3.6) = 4 (sigma = R > dx_ref).
    n, dx = 8, 1e-3 / 64  # the bench's cell (gpucav/benches/nuclei.py DX)
    assert np.ceil(3.0 * (dx * dx * dx) ** (1.0 / 3.0) / dx) == 4  # the round-off the test is about (host pow)
    g = GridInfo((0, 0, 0), (n * dx,) * 3, (n, n, n), (2, 2, 2), (0,) * 6)
    for width, R, S in ((1.0, 0.02 * dx, 3), (1.5, 0.02 * dx, 5), (1.0, 1.2 * dx, 4)):
        s = NucleiSolver(NucleiConfig(kernel_width=width), WATER, g, capacity=1)
        s.add(np.array([[0.5 * n * dx] * 3]), np.array([R]), np.zeros((1, 3)), np.array([1e5]))
        s.prepare()
        assert int(s.maxima.numpy()[0]) == S, (width, R, int(s.maxima.numpy()[0]))
