"""Bubble clouds: the interacting-bubble reference (gpucav/nuclei/cloud_reference.py), the collapse record of
the nuclei kernels, and (slow) the bubble_cloud_collapse case against the isolated and interacting bubbles
under the drive the grid delivers at the cloud."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gpucav import cases
from gpucav.bubble import BubbleParams, keller_herring_accel
from gpucav.device import select
from gpucav.nuclei.cloud_reference import Liquid, influence_matrix, interacting_cloud
from gpucav.nuclei.options import NucleiConfig
from gpucav.nuclei.solver import GridInfo, LiquidProps, NucleiSolver
from gpucav.simulation import build_simulation

WATER = Liquid(rho=1000.0, c=1500.0, mu=1e-3, sigma=0.0728, pv=2340.0, k=1.4)
P0, DP, TAU = 1e5, 1.3e5, 1.75e-6


def drive(t):
    return P0 - DP * math.sin(math.pi * t / TAU) ** 2 if t < TAU else P0


def drive_rate(t):
    return -DP * math.pi / TAU * math.sin(2 * math.pi * t / TAU) if t < TAU else 0.0


def _ode_extrema(R0, pg0, t_end, p=drive, dp=drive_rate):
    """(t, R) of every maximum and every minimum of R of gpucav.bubble's Keller-Miksis ODE (R' = 0 events)."""
    prm = BubbleParams(R0, pg0, WATER.k, WATER.pv, WATER.sigma, WATER.mu, WATER.rho, WATER.c, 1.0, 1.0, 1.0)

    def f(t, y):
        return [y[1], keller_herring_accel(y[0], y[1], p(t), prm, dp_enc_dt=dp(t))]

    def turn(t, y):
        return y[1]

    sol = solve_ivp(f, (0.0, t_end), [R0, 0.0], method="Radau", rtol=1e-10, atol=[1e-15, 1e-9], events=turn)
    te, ye = sol.t_events[0], sol.y_events[0]
    acc = np.array([f(t, y)[1] for t, y in zip(te, ye)])
    return [(t, y[0]) for t, y, a in zip(te, ye, acc) if a < 0], [(t, y[0]) for t, y, a in zip(te, ye, acc) if a > 0]


def _max_then_collapse(R0, pg0, t_end, p=drive, dp=drive_rate):
    """The largest maximum and the first minimum after it, and the number of minima before that maximum."""
    maxima, minima = _ode_extrema(R0, pg0, t_end, p, dp)
    mx = max(maxima, key=lambda e: e[1])
    mn = next(e for e in minima if e[0] > mx[0])
    return mx, mn, sum(1 for e in minima if e[0] < mx[0])


def test_one_interacting_bubble_is_the_keller_miksis_ode():
    # N = 1: no interaction, so the reference must reproduce gpucav.bubble's Keller-Miksis ODE under the same
    # sin^2 drive: R_max and the collapse time to the integrators' tolerance (RK45 at rtol 1e-8 against Radau
    # at 1e-10; 1e-5 allows for the record's linear R' interpolation between accepted steps of <= 5 ns)
    R0 = 2e-6
    pg0 = P0 + 2 * WATER.sigma / R0 - WATER.pv
    o = interacting_cloud([[0.0, 0.0, 0.0]], [R0], [pg0], WATER, drive, drive_rate, 2.2e-6)
    (t_mx, R_mx), (t_mn, R_mn), _ = _max_then_collapse(R0, pg0, 2.2e-6)
    assert abs(o["R_max"][0] / R_mx - 1) < 1e-5
    assert abs(o["t_min"][0] / t_mn - 1) < 1e-5
    assert abs(o["R_min"][0] / R_mn - 1) < 1e-3  # the record's R at the turn from linear R' interpolation


def test_wall_image_equals_explicit_mirror_bubble():
    # A bubble at height h over a wall (one mirror plane) and the same bubble with its mirror image placed by hand
    # in free space are the same potential flow: the histories agree to round-off of the integrator (same steps)
    R0, h = 2e-6, 15e-6
    pg0 = P0 + 2 * WATER.sigma / R0 - WATER.pv
    a = interacting_cloud([[0, 0, h]], [R0], [pg0], WATER, drive, drive_rate, 2.2e-6, mirrors=[(2, 0.0)])
    b = interacting_cloud([[0, 0, h], [0, 0, -h]], [R0, R0], [pg0, pg0], WATER, drive, drive_rate, 2.2e-6)
    assert abs(a["t_min"][0] / b["t_min"][0] - 1) < 1e-6 and abs(a["R_max"][0] / b["R_max"][0] - 1) < 1e-6
    # and the wall matters: the pair collapses later than the free bubble (Rayleigh time grows near a wall)
    free = interacting_cloud([[0, 0, h]], [R0], [pg0], WATER, drive, drive_rate, 2.2e-6)
    assert a["t_min"][0] > free["t_min"][0] * 1.01
    M = influence_matrix(np.array([[0.0, 0.0, 1.0]]), [(2, 0.0)])
    assert abs(M[0, 0] - 0.5) < 1e-15  # image at distance 2


def test_collapse_record_skips_a_wobble_before_the_growth():
    # One pinned nucleus fed a scripted encountered pressure: first a small rise (the bubble compresses: a
    # minimum of R before any maximum), then the sin^2 dip.  The record must hold the largest maximum and the
    # first minimum after it, as the ODE under the same pressure history has them (the old rule, "first minimum
    # after the first maximum, if no minimum came before", lost the collapse: t_min = 0).  Flow steps of 2 ns
    # with p_enc linear in between: the nucleus' Keller-Miksis with the secant dp/dt; tolerance 0.5 % on times
    # (the secant's O(dt^2) and the record's linear R' interpolation), 0.2 % on R_max.
    def p(t):
        bump = 2e3 * math.sin(math.pi * t / 0.2e-6) ** 2 if t < 0.2e-6 else 0.0
        return drive(max(t - 0.2e-6, 0.0)) + bump if t >= 0.2e-6 else P0 + bump

    def dp(t):
        if t < 0.2e-6:
            return 2e3 * math.pi / 0.2e-6 * math.sin(2 * math.pi * t / 0.2e-6)
        return drive_rate(t - 0.2e-6)

    g = GridInfo((0, 0, 0), (1e-3,) * 3, (4, 4, 4), (2, 2, 2), (0,) * 6)
    lq = LiquidProps(WATER.rho, WATER.c, WATER.mu, WATER.sigma, WATER.pv)
    s = NucleiSolver(NucleiConfig(two_way=False, move=False, self_correction=False), lq, g, capacity=1)
    R0 = 2e-6
    s.add(np.array([[5e-4, 5e-4, 5e-4]]), np.array([R0]), np.zeros((1, 3)), np.array([P0]))
    dt, t = 2e-9, 0.0
    s.p_new.assign(np.array([p(0.0)]))
    s.p_old.assign(np.array([p(0.0)]))
    s.sampled = True
    s.prepare()
    while t < 2.6e-6 - 1e-15:
        s.p_new.assign(np.array([p(t + dt)]))
        s.step(t, dt)
        t += dt
    ext = s.ext.numpy()[0]
    (t_mx, R_mx), (t_mn, _), early = _max_then_collapse(R0, float(s.pg0.numpy()[0]), 2.6e-6, p, dp)
    assert early >= 1  # the scripted bump does make a minimum before the growth
    assert ext[5] >= 2  # minima counted: the early one and the collapse
    assert abs(ext[1] / R_mx - 1) < 2e-3 and abs(ext[0] / t_mx - 1) < 5e-3
    assert ext[2] > ext[0] and abs(ext[2] / t_mn - 1) < 5e-3


def _grid_drive(case) -> tuple[np.ndarray, np.ndarray]:
    """The pressure the grid itself puts at the cloud: the case with one-way nuclei (they sample the fluid and do
    not act on it), the mean over the nuclei of their sampled pressure after every step: (t, p)."""
    sim = build_simulation(cases.build(case, {"nuclei.two_way": "false"}, {}), select("cpu"))
    ts, ps = [0.0], [P0]
    step = sim.nuclei.step

    def record(t, dt):
        step(t, dt)
        s = sim.nuclei.solver
        ts.append(t + dt)
        ps.append(float(s.p_new.numpy()[: s.used].mean()))

    sim.nuclei.step = record
    sim.advance()
    return np.array(ts), np.array(ps)


@pytest.mark.slow
def test_cloud_collapses_outside_in_like_interacting_bubbles():
    # bubble_cloud_collapse on the CPU (15^3 cells of 40 um, 31 nuclei of the octant, 6 us), twice (~2 x 4 min on
    # 2 cores): two-way, and one-way for the drive the grid delivers.  The far-field faces (580 um to 1 mm from the
    # centre) impose p_inf(t) on a compressible liquid; at the drive's 1.75 us (k a = 1.4) the grid's pressure at
    # the cloud is a focused standing wave, not p_inf: its dip reaches -86..-92 kPa (p_inf: -30 kPa) 0.18 us
    # later.  So the references must take that drive: under p_inf(t) the interacting bubbles grew to 3.4-3.8 um
    # and the Euler-Lagrange ones to 4.1 (the old 10 % collapse-time bound compared two different drives:
    # -7.3 / +11.0 / +8.9 %).  Under the grid's drive (mean over the nuclei; spread 5 %):
    # - R_max of every shell within 10 % of the interacting bubbles' (observed -4.7 / -2.6 / -5.1 %; one-way
    #   6.3 um: the collective shielding both models carry is a third of R_max; the grid smooths the near
    #   neighbours' part, ~R/d = 7-20 % of the drive each, over sigma = 60 um > spacing 20-60 um);
    # - each shell's collapse time between the isolated bubble's (2.150 us: no interaction) and the interacting
    #   bubbles' (incompressible: every neighbour's pressure arrives at once; on the grid it travels at c across
    #   a cloud of 464 um, 0.31 us, and reaches the collapse weakened): observed 2.42 / 2.36 / 2.24 us within
    #   [2.150, 2.81 / 2.52 / 2.43];
    # - outside-in in both models, the inner shell later than the outer one.
    # The claim "inner shell later and harder than the isolated bubble" holds against the isolated bubble
    # under p_inf(t) (1.69 us, 2.6 MPa); under the grid's own drive the isolated bubble collapses at 224 MPa,
    # 10 x the inner shell's 22.9 MPa (the interacting model: 134 MPa): the cloud shields, it does not focus here.
    case = cases.build("bubble_cloud_collapse", {}, {})
    sim = build_simulation(case, select("cpu"))
    sim.advance()
    s = {k: v[0] for k, v in sim.summary().items()}
    ref_t, ref_p = s["reference_collapse_time"], s["reference_peak_pressure"]
    shells = [k for k in range(4) if s[f"shell{k}_count"] > 0]
    inner, outer = shells[0], shells[-1]
    assert s["collapsed_fraction"] > 0.9
    assert s[f"shell{inner}_collapse_time"] > s[f"shell{outer}_collapse_time"] > ref_t
    assert s[f"shell{inner}_peak_pressure"] > ref_p
    assert s["fluid_pressure_floor_count"] == 0 and s["nuclei_cap_hits"] == 0
    t, p = _grid_drive("bubble_cloud_collapse")
    assert p.min() < P0 - 1.3 * DP  # the focused dip (the reason for this reference)
    rate = np.gradient(p, t)
    nc = case.nuclei
    pos = np.array([b.position for b in nc.bubbles])
    R0 = np.array([b.R0 for b in nc.bubbles])
    pg0 = nc.equilibrium_pressure + 2 * WATER.sigma / R0 - WATER.pv
    f, df = (lambda x: float(np.interp(x, t, p))), (lambda x: float(np.interp(x, t, rate)))
    mirrors = [(0, 0.0), (1, 0.0), (2, 0.0)]
    inter = interacting_cloud(pos, R0, pg0, WATER, f, df, case.time.t_end, mirrors=mirrors)
    iso = interacting_cloud(pos[:1], R0[:1], pg0[:1], WATER, f, df, case.time.t_end)
    shell = np.minimum((np.linalg.norm(pos, axis=1) / nc.cloud_radius * nc.shells).astype(int), nc.shells - 1)
    ti = {k: float(np.nanmean(inter["t_min"][shell == k])) for k in shells}
    assert ti[inner] > ti[outer]
    for k in shells:
        assert abs(s[f"shell{k}_R_max"] / float(np.nanmean(inter["R_max"][shell == k])) - 1) < 0.10
        assert iso["t_min"][0] < s[f"shell{k}_collapse_time"] < ti[k]


def test_broken_nucleus_stops_with_step_time_and_cell():
    # A nucleus whose encountered pressure turns NaN ends up with a non-finite radius: the kernel counts it
    # (counters[2]) and the adapter raises BlowUp naming the nuclei step, the time and the home cell
    from gpucav.contracts import BlowUp

    case = cases.build("nuclei_single_bubble", {}, {"dx_over_Rmax": "4"})
    sim = build_simulation(case, select("cpu"))
    nu = sim.nuclei
    nu.sample_fluid(sim.fluid)
    nu.solver.p_new.assign(np.array([np.nan]))
    with pytest.raises(BlowUp) as e:
        nu.step(0.0, 1e-9)
    assert e.value.step == 1 and e.value.t == 1e-9 and "cell (i, j, k) = (0, 0, 0)" in e.value.where
