"""Bubble clouds: the interacting-bubble reference (gpucav/nuclei/cloud_reference.py), the collapse record of
the nuclei kernels, the pre-compensated far-field drive of the bubble_cloud_collapse case (it must deliver the
nominal p_inf(t) at the cloud) and (slow) the two-way cloud against the isolated and interacting bubbles under
that same drive."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gpucav import cases
from gpucav.bubble import BubbleParams, keller_herring_accel
from gpucav.device import select
from gpucav.driving import driving_pressure, driving_pressure_rate
from gpucav.nuclei.cloud_reference import (Liquid, influence_matrix, interacting_cloud, retarded_cloud,
                                           spherical_wave_drive)
from gpucav.nuclei.options import NucleiConfig, ReferenceField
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


def test_retarded_cloud_of_one_bubble_is_the_interacting_one():
    # With one bubble (no neighbours) the retarded model is the same Keller-Miksis equation integrated by fixed-step
    # RK4 at 0.5 ns instead of adaptive RK45: R_max, t_min, R_min to 1e-5 (measured 1e-7 .. 2e-7).  With a wall
    # image at 20 um (travel time 13 ns) the image's pressure arrives late: the collapse is still delayed by the
    # wall (> 1 % as for the incompressible image).  A step longer than the shortest travel time is refused.
    R0 = 2e-6
    pg0 = P0 + 2 * WATER.sigma / R0 - WATER.pv
    a = retarded_cloud([[0.0, 0.0, 0.0]], [R0], [pg0], WATER, drive, drive_rate, 2.2e-6)
    b = interacting_cloud([[0.0, 0.0, 0.0]], [R0], [pg0], WATER, drive, drive_rate, 2.2e-6)
    for key in ("R_max", "t_min", "R_min"):
        assert abs(a[key][0] / b[key][0] - 1) < 1e-5
    w = retarded_cloud([[0, 0, 10e-6]], [R0], [pg0], WATER, drive, drive_rate, 2.2e-6, mirrors=[(2, 0.0)])
    assert w["t_min"][0] > a["t_min"][0] * 1.01
    with pytest.raises(ValueError, match="travel time"):
        retarded_cloud([[0, 0, 10e-6]], [R0], [pg0], WATER, drive, drive_rate, 1e-7, mirrors=[(2, 0.0)], step=20e-9)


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


def _case_module():
    return cases.load_module("bubble_cloud_collapse")


def test_compensated_drive_inverts_the_sphere_response():
    # The case's far-field table is the inverse of the sphere model's centre response p(0, t) = q(t - T) +
    # T q'(t - T) (q = p_b - p0, T = a_eff / c): pushed back through that model it must give the nominal sin^2 at
    # the cloud.  Evaluated at the table's segment midpoints with the segment slopes (linear interpolation and the
    # secant slope err by ~3 Pa each at 5 ns steps), so 20 Pa (1.5e-4 dp).  The table starts and ends at p0,
    # and a delay shorter than the model's lead T is refused (the drive would have to start before t = 0).
    mod = _case_module()
    case = mod.make_case()
    drv, nom = case.driving, case.nuclei.reference_driving
    assert drv.kind.value == "table" and nom.kind.value == "sine_squared" and nom.t0 == pytest.approx(0.5e-6)
    assert case.nuclei.reference_field == ReferenceField.SPHERICAL_WAVE
    t, p = np.array(drv.table_t), np.array(drv.table_p)
    assert p[0] == P0 and p[-1] == P0 and t[0] == 0.0
    L = case.fluid.axes[0].hi
    T = mod.A_EFF_OVER_L * L / mod.water_sound_speed(P0)
    tm = 0.5 * (t[1:] + t[:-1])
    centre = 0.5 * (p[1:] + p[:-1]) - P0 + T * np.diff(p) / np.diff(t)
    assert np.abs(centre - (driving_pressure(nom, tm + T) - P0)).max() < 20.0
    # and the focusing it undoes: the nominal drive itself on the faces gives the model's centre a dip of
    # -dp (1/2 + sqrt(1/4 + (pi T / tau)^2)) (the derivative term): -193 kPa against -130 kPa (the grid's centre
    # under the nominal drive: -193.3 kPa, i.e. -93.3 kPa absolute)
    tt = np.linspace(0.0, 3e-6, 3001)
    raw = driving_pressure(nom, tt - T) - P0 + T * driving_pressure_rate(nom, tt - T)
    assert raw.min() == pytest.approx(-DP * (0.5 + math.hypot(0.5, math.pi * T / TAU)), rel=1e-4)
    with pytest.raises(ValueError, match="delay"):
        mod.make_case(delay=0.3e-6)


def test_spherical_wave_drive_is_the_window_average():
    # The incident field of a spherical wave with centre value p_ref(t): p(r, t) = c / (2r) int_{t-r/c}^{t+r/c}
    # p_ref ds.  For the sin^2 dip with the window inside the dip it is p0 - dp/2 (1 - cos(2 pi (t - d) / tau)
    # sinc(2 pi r / (c tau))): at the cloud's edge (232 um) the dip is -26.6 kPa, not -30.  Against that closed
    # form to 1 Pa (the cumulative trapezoid at 1 ns), the rate to 1e-6 relative (exact differences of p_ref);
    # r = 0 is p_ref itself.
    d, c = 0.5e-6, 1483.25
    ref = lambda t: P0 - DP * math.sin(math.pi * (t - d) / TAU) ** 2 if d <= t <= d + TAU else P0  # noqa: E731
    dref = lambda t: -DP * math.pi / TAU * math.sin(2 * math.pi * (t - d) / TAU) if d <= t <= d + TAU else 0.0  # noqa: E731
    r = np.array([0.0, 100e-6, 232e-6])
    p, dp = spherical_wave_drive(ref, dref, r, c, 3e-6)
    w = r / c
    x = 2 * math.pi * w / TAU
    sinc = np.where(x > 0, np.sin(x) / np.where(x > 0, x, 1.0), 1.0)
    for t in (0.8e-6, 1.375e-6, 1.9e-6):
        exact = P0 - 0.5 * DP * (1 - np.cos(2 * np.pi * (t - d) / TAU) * sinc)
        assert np.abs(p(t) - exact).max() < 1.0
        rate = -0.5 * DP * 2 * np.pi / TAU * np.sin(2 * np.pi * (t - d) / TAU) * sinc
        assert np.allclose(dp(t), rate, rtol=1e-6, atol=1e-3 * DP / TAU)
    assert p(1.375e-6)[2] == pytest.approx(-26.6e3, abs=50.0)
    assert p(1.375e-6)[0] == ref(1.375e-6)


def test_reports_take_the_reference_drive_not_the_far_field_table():
    # The cloud report's references (the isolated-bubble ODE, the interacting bubbles) must run under the drive at
    # the cloud (nuclei.reference_driving), not under the pre-compensated far-field table: the adapter's isolated
    # bubble is the Keller-Miksis ODE under the nominal sin^2 started at the delay (collapse at 0.5 + 1.694 us)
    case = cases.build("bubble_cloud_collapse", {}, {})
    sim = build_simulation(case, select("cpu"))
    assert sim.nuclei.reference_drive() is case.nuclei.reference_driving
    R0 = 2e-6
    pg0 = P0 + 2 * WATER.sigma / R0 - WATER.pv
    d = case.nuclei.reference_driving.t0
    _, (t_mn, _), _ = _max_then_collapse(R0, pg0, 3e-6, lambda t: drive(t - d) if t >= d else P0,
                                         lambda t: drive_rate(t - d) if t >= d else 0.0)
    assert abs(sim.nuclei.reference_ode(R0, pg0)[2] / t_mn - 1) < 1e-5


def _one_way_cloud(t_end: float):
    """The case to t_end with one-way nuclei (they sample the fluid and do not act on it): (case, t, p at the
    centre cell after every step, the nuclei's sampled p_enc after every step, the solver)."""
    case = cases.build("bubble_cloud_collapse", {"nuclei.two_way": "false", "time.t_end": str(t_end)}, {})
    sim = build_simulation(case, select("cpu"))
    ts, pc, pn = [0.0], [P0], [np.full(len(case.nuclei.bubbles), P0)]

    def record(t):
        s = sim.nuclei.solver
        ts.append(t)
        pc.append(float(sim.fluid.solver.primitives_numpy()["p"][0, 0, 0]))
        pn.append(s.p_new.numpy()[: s.used].copy())

    sim.on_progress = record
    sim.advance()
    return case, np.array(ts), np.array(pc), np.array(pn), sim.nuclei.solver


def test_far_field_delivers_the_nominal_drive_at_the_cloud():
    # bubble_cloud_collapse with one-way nuclei to 2.6 us (the dip at the cloud is 0.5 - 2.25 us; the nuclei's
    # collapse ~2.2 us), 15^3 cells of 40 um.  Without the compensation the faces' p_inf(t) reaches the centre as
    # a focused dip of -93 kPa (67 % of dp off, 0.18 us late; tools/cloud_drive_study.py).  With it:
    # - the centre cell follows the nominal p_inf(t) within 2 % of dp (2.6 kPa) at every step (measured 1.13 %,
    #   rms 0.51 %; 0.75 % at dx = 20 um): the residual is the sphere model's of the cube (its a_eff fit to the
    #   uncompensated centre response leaves 0.9 % dp rms, the delays from the faces at 600 um to the corners at
    #   1.04 mm being one number in the model);
    # - every nucleus' sampled pressure follows the spherical incident wave at its distance within 2 % of dp (the
    #   same model error; measured 0.73 %), while it differs from the uniform p_inf(t) by up to 2.8 % (the outer
    #   nuclei's dip is up to 3.4 kPa shallower: the liquid is not compact across the cloud, k r = 0.56);
    # - so each one-way nucleus (the innermost, the median, the outermost) grows and collapses as the
    #   Keller-Miksis ODE under that incident wave: R_max and the collapse time within 1 % (the sampled drive's
    #   error, <= 0.75 % dp, could move R_max by up to ~1 %: near the dip the ODE's R_max changes 1.4 % per % of
    #   dp; measured <= 0.04 % and <= 0.17 %); under the uniform p_inf(t) the outermost nucleus would be > 2 %
    #   larger (measured 3.3 %): the check resolves the difference.
    case, t, pc, pn, s = _one_way_cloud(2.6e-6)
    nom = case.nuclei.reference_driving
    assert np.abs(pc - driving_pressure(nom, t)).max() < 0.02 * DP
    pos = s.pos.numpy()[: s.used]
    r = np.linalg.norm(pos, axis=1)
    inc, dinc = spherical_wave_drive(lambda x: driving_pressure(nom, x), lambda x: driving_pressure_rate(nom, x), r,
                                     WATER.c, 2.6e-6)
    p_inc = np.array([inc(x) for x in t])
    assert np.abs(pn[1:] - p_inc[1:]).max() < 0.02 * DP
    ext = s.ext.numpy()[: s.used]
    R0, pg0 = s.R0.numpy()[: s.used], s.pg0.numpy()[: s.used]
    for i in (int(np.argmin(r)), int(np.argsort(r)[len(r) // 2]), int(np.argmax(r))):
        p1, dp1 = spherical_wave_drive(lambda x: driving_pressure(nom, x), lambda x: driving_pressure_rate(nom, x),
                                       r[i:i + 1], WATER.c, 2.6e-6)
        o = interacting_cloud(pos[i:i + 1], R0[i:i + 1], pg0[i:i + 1], WATER, p1, dp1, 2.6e-6)
        assert abs(ext[i, 1] / o["R_max"][0] - 1) < 0.01 and abs(ext[i, 2] / o["t_min"][0] - 1) < 0.01
    i = int(np.argmax(r))
    uni = interacting_cloud(pos[i:i + 1], R0[i:i + 1], pg0[i:i + 1], WATER, lambda x: driving_pressure(nom, x),
                            lambda x: driving_pressure_rate(nom, x), 2.6e-6)
    assert ext[i, 1] < 0.98 * uni["R_max"][0]


@pytest.fixture(scope="module")
def two_way_cloud():
    """bubble_cloud_collapse as it is (two-way, 6.5 us, with the three references; ~35-50 s on the CPU): summary,
    case."""
    case = cases.build("bubble_cloud_collapse", {}, {})
    sim = build_simulation(case, select("cpu"))
    sim.advance()
    return {k: v[0] for k, v in sim.summary().items()}, case


def _shells(s):
    return [k for k in range(4) if s[f"shell{k}_count"] > 0]


# The two-way cloud (15^3 cells of 40 um, 31 nuclei of the octant) under the drive that arrives at it, and three
# references under the same drive: the isolated bubble under p_inf(t) (reference_*), and the same nuclei as
# interacting point bubbles, each under the spherical incident wave at its distance (the drive that
# test_far_field_delivers_the_nominal_drive_at_the_cloud measures), with the interaction either instantaneous
# (incompressible, *_interacting) or arriving a travel time d/c late (*_retarded; cloud_reference.retarded_cloud).
# Observed (times from t = 0; the dip at the cloud starts at 0.5 us; dx = 20 um in brackets):
#   shell  n  R_max [um] E-L / retarded / incompressible   collapse [us] E-L / retarded / incompr.   peak gas p [MPa]
#   1      5  3.267 (3.270) / 3.267 / 3.756               2.514 (2.560) / 2.583 / 3.095            1.41 (1.86) / 2.24 / 28.4
#   2      7  3.210 (3.216) / 3.209 / 3.397               2.476 (2.509) / 2.522 / 2.613            0.64 (0.73) / 0.73 / 3.46
#   3     19  3.164 (3.161) / 3.164 / 3.337               2.387 (2.407) / 2.420 / 2.546            0.31 (0.33) / 0.35 / 0.82
#   isolated bubble: R_max 3.749 um, collapse 2.194 us, 2.56 MPa
# The grid carries the interaction at c (across the cloud, 464 um, in 0.31 us against a growth of ~0.7 us): the
# incompressible model, where it arrives at once, is not the like-for-like reference (its inner shell grows as
# much as an isolated bubble, 3.76 um, the acceleration and deceleration phases' neighbour pressures cancelling);
# the retarded one is, and the Euler-Lagrange cloud matches it.


@pytest.mark.slow
def test_cloud_collapses_outside_in_between_isolated_and_interacting(two_way_cloud):
    # - every nucleus collapses (collapsed_fraction 1.0), no pressure floor, no sub-step cap;
    # - outside-in in all three cloud models: the inner shell collapses later than the outer one;
    # - each shell's collapse time between the isolated bubble's (no interaction) and the incompressible
    #   interacting bubbles' (the most shielding: every neighbour's pressure at once)
    s, case = two_way_cloud
    ref_t = s["reference_collapse_time"]
    assert abs(ref_t - (case.nuclei.reference_driving.t0 + 1.694e-6)) < 2e-9  # the isolated bubble under p_inf
    shells = _shells(s)
    inner, outer = shells[0], shells[-1]
    assert s["collapsed_fraction"] > 0.9
    assert s["fluid_pressure_floor_count"] == 0 and s["nuclei_cap_hits"] == 0
    for tag in ("", "_interacting", "_retarded"):
        assert s[f"shell{inner}_collapse_time{tag}"] > s[f"shell{outer}_collapse_time{tag}"]
    for k in shells:
        assert ref_t < s[f"shell{k}_collapse_time"] < s[f"shell{k}_collapse_time_interacting"]


@pytest.mark.slow
def test_cloud_matches_the_retarded_interacting_bubbles(two_way_cloud):
    # Like-for-like (same drive, interaction at the speed of sound): each shell's R_max and collapse time within
    # 3 % of the retarded interacting bubbles' (the issue's bar for one nucleus against its ODE; the drive itself
    # is delivered within 0.73 % of dp, worth <= 1 % in R_max).  Measured: R_max -0.01 / +0.02 / -0.01 %, collapse
    # time -2.66 / -1.82 / -1.37 % (dx = 20 um: -0.9 / -0.5 / -0.5 %: the grid's error, converging).  And the
    # cloud focuses inwards in both: the inner shell's peak gas pressure is the highest.
    s, _ = two_way_cloud
    shells = _shells(s)
    for k in shells:
        assert abs(s[f"shell{k}_R_max"] / s[f"shell{k}_R_max_retarded"] - 1) < 0.03
        assert abs(s[f"shell{k}_collapse_time"] / s[f"shell{k}_collapse_time_retarded"] - 1) < 0.03
    for tag in ("", "_retarded"):
        peaks = [s[f"shell{k}_peak_pressure{tag}"] for k in shells]
        assert peaks == sorted(peaks, reverse=True)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="at dx = 40 um the inner shell's collapse is too soft: peak gas pressure 1.41 "
                   "vs 2.24 MPa of the retarded interacting bubbles (-37 %; R_min +12 %); shells 2, 3: -12, -11 %; at "
                   "dx = 20 um 1.86 MPa (-17 %), i.e. converging, but not within the bar on the CPU grid")
def test_cloud_peak_pressure_within_the_R_min_bar_of_the_retarded_bubbles(two_way_cloud):
    # The R_min bar for one nucleus (5 %) as a peak gas pressure, p_g0 (R0 / R_min)^(3k): 1.05^4.2 - 1 = 23 %
    s, _ = two_way_cloud
    for k in _shells(s):
        assert abs(s[f"shell{k}_peak_pressure"] / s[f"shell{k}_peak_pressure_retarded"] - 1) < 0.23


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the issue's 'inner bubbles collapse harder than an isolated bubble' holds only "
                   "in the incompressible interacting model (28.4 vs 2.56 MPa): like-for-like the retarded model's "
                   "inner shell reaches 2.24 MPa and the Euler-Lagrange one 1.41 MPa (1.86 at dx = 20 um), both below "
                   "the isolated bubble (they grow to 3.27 um, not 3.75: the cloud shields); the old pass compared a "
                   "cloud under the grid's focused -90 kPa dip with the isolated bubble under -30 kPa")
def test_inner_shell_collapses_harder_than_the_isolated_bubble(two_way_cloud):
    s, _ = two_way_cloud
    inner = _shells(s)[0]
    assert s[f"shell{inner}_peak_pressure"] > s["reference_peak_pressure"]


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
