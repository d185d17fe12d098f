"""Verification of the spherical bubble ODEs against analytic results."""
from __future__ import annotations


import numpy as np
import pytest

from gpucav.bubble import SphericalBubble, BubbleParams, minnaert_frequency, rayleigh_time, rp_energy
from gpucav.bubble.options import BubbleModel, SphericalBubbleConfig
from gpucav.config import LiquidConfig
from gpucav.driving import DriveKind, DrivingPressure, driving_pressure


def _run(bubble, liquid, driving, t_end, n=200):
    s = SphericalBubble(bubble, liquid, driving)
    ts = np.linspace(0.0, t_end, n + 1)
    R = [s.y[0]]
    Rd = [s.y[1]]
    for a, b in zip(ts, ts[1:]):
        s.advance(a, b - a)
        R.append(s.y[0])
        Rd.append(s.y[1])
    return s, ts, np.array(R), np.array(Rd)


def _empty(**kw):
    return SphericalBubbleConfig(R0=1e-3, equilibrium_pressure=None, p_gas0=0.0, include_vapor=False,
                                 include_surface_tension=False, include_viscosity=False, **kw)


def test_rayleigh_collapse_time():
    # The ODE is integrated to rtol 1e-9 and stopped at R = 1e-4 R0; the time left from there to
    # R = 0 is ~(1e-4)^2.5 t_c.  The only other error is the 6-digit Rayleigh constant 0.914681,
    # so the tolerance is 2e-6 relative (the constant's rounding is 5e-7).
    liquid = LiquidConfig(density=998.0)
    s, *_ = _run(_empty(), liquid, DrivingPressure(p0=2.0e5), 1.0e-4, n=20)
    t_ray = rayleigh_time(1e-3, 2.0e5, 998.0)
    assert s.collapsed_at is not None
    assert s.collapsed_at == pytest.approx(t_ray, rel=2e-6)


@pytest.mark.parametrize("model", [BubbleModel.KELLER_HERRING, BubbleModel.GILMORE])
def test_compressible_collapse_is_slower_than_rayleigh_but_close(model):
    # Liquid compressibility delays an empty collapse by O(Rdot/c); for R0 = 1 mm and dp = 1 bar the
    # wall speed stays far below c over most of the collapse, so t_c is within 1 % of Rayleigh's.
    s, *_ = _run(_empty(model=model), LiquidConfig(), DrivingPressure(p0=1e5), 1.0e-4, n=20)
    t_ray = rayleigh_time(1e-3, 1e5, 1000.0)
    assert s.collapsed_at is not None
    assert 1.0 <= s.collapsed_at / t_ray < 1.01


def test_energy_conserved_inviscid_rp():
    # mu = 0 and constant p_inf: rp_energy is an exact invariant of the ODE.  Integrated to rtol 1e-10
    # through two collapses and rebounds the drift must stay below 1e-6 of the energy exchanged.
    b = SphericalBubbleConfig(R0=10e-6, equilibrium_pressure=1e6, include_viscosity=False, rtol=1e-10)
    liquid = LiquidConfig()
    drv = DrivingPressure(p0=1e5)
    s, ts, R, Rd = _run(b, liquid, drv, 12e-6, n=300)
    prm = s.prm
    E = rp_energy(R, Rd, prm, 1e5)
    scale = np.max(E) - np.min(E) + abs(E[0])
    assert np.max(np.abs(E - E[0])) / scale < 1e-6
    # and the bubble really went through collapse and rebound
    assert R.max() > 2.3 * 10e-6 and len([e for e in s.extrema if e[2] < 0]) >= 2


def test_small_oscillation_matches_minnaert():
    # A 1 mm air bubble displaced by 0.1 %: nonlinear frequency shift ~ eps^2 ~ 1e-6; no surface tension
    # or viscosity, so the period must match Minnaert's to 0.2 % (zero-crossing timing error < 0.05 %).
    p0, R0 = 1e5, 1e-3
    b = SphericalBubbleConfig(R0=R0 * 1.001, equilibrium_pressure=None, p_gas0=p0 * (1.001) ** (-4.2),
                              polytropic_k=1.4, include_vapor=False, include_surface_tension=False,
                              include_viscosity=False, rtol=1e-11)
    f0 = minnaert_frequency(R0, p0, 1000.0, 1.4)
    T = 1 / f0
    s, ts, R, Rd = _run(b, LiquidConfig(), DrivingPressure(p0=p0), 10 * T, n=800)
    x = R - R0
    idx = np.where((x[:-1] > 0) & (x[1:] <= 0))[0]
    tz = ts[idx] + x[idx] / (x[idx] - x[idx + 1]) * (ts[idx + 1] - ts[idx])
    period = np.mean(np.diff(tz))
    assert period == pytest.approx(T, rel=2e-3)


@pytest.mark.parametrize("model", [BubbleModel.KELLER_HERRING, BubbleModel.GILMORE])
def test_compressible_models_tend_to_rp(model):
    # Both corrections are O(Rdot/c): with c raised 1000x the Fig. 2 radius history must agree with
    # Rayleigh-Plesset to 1e-4 relative (the O(1/c) terms scale down 1000x from a ~5 % effect).
    base = dict(R0=10e-6, equilibrium_pressure=1e6)
    drv = DrivingPressure(p0=1e5)
    fast = LiquidConfig(sound_speed=1.5e6, tait_b=3.046e14)
    _, _, R_rp, _ = _run(SphericalBubbleConfig(**base), fast, drv, 6e-6, n=60)
    _, _, R_c, _ = _run(SphericalBubbleConfig(model=model, **base), fast, drv, 6e-6, n=60)
    assert np.max(np.abs(R_c - R_rp)) / R_rp.max() < 1e-4
    # and with real water the difference is visible but small (damping of the rebound)
    _, _, R_w, _ = _run(SphericalBubbleConfig(model=model, **base), LiquidConfig(), drv, 6e-6, n=60)
    assert 1e-4 < np.max(np.abs(R_w - R_rp)) / R_rp.max() < 0.1


def test_fig02_matches_paper():
    # Paper Fig. 2: R_max ~ 27 um and gas pressure ~0.015 MPa at R_max (issue: within 5 %, 0.010-0.025 MPa).
    b = SphericalBubbleConfig(R0=10e-6, equilibrium_pressure=1e6, polytropic_k=1.4)
    drv = DrivingPressure(kind=DriveKind.STEP, p0=1e6, p1=1e5, t0=0.0)
    s, *_ = _run(b, LiquidConfig(), drv, 6e-6, n=60)
    t_max, R_max, t_min, R_min = s.first_max_and_collapse()
    assert R_max == pytest.approx(27e-6, rel=0.05)
    assert 0.010e6 <= s.prm.gas_pressure(R_max) <= 0.025e6
    assert t_max < t_min < 6e-6 and R_min < 1.2 * 10e-6


def test_driving_pressure_shapes():
    ramp = DrivingPressure(kind=DriveKind.RAMP, p0=1.0, p1=3.0, t0=1.0, t1=2.0)
    assert driving_pressure(ramp, [0.5, 1.5, 2.5]).tolist() == [1.0, 2.0, 3.0]
    pulse = DrivingPressure(kind=DriveKind.PULSE, p0=1.0, p1=0.0, t0=1.0, t1=2.0)
    assert driving_pressure(pulse, [0.5, 1.5, 2.5]).tolist() == [1.0, 0.0, 1.0]
    sine = DrivingPressure(kind=DriveKind.SINE, p0=1.0, amplitude=0.5, frequency=1.0)
    assert driving_pressure(sine, 0.25) == pytest.approx(1.5)
    tab = DrivingPressure(kind=DriveKind.TABLE, table_t=(0.0, 1.0), table_p=(0.0, 10.0))
    assert driving_pressure(tab, 0.3) == pytest.approx(3.0)


def test_equilibrium_nucleus_stays_at_rest():
    # p_g0 is set from mechanical equilibrium, so with p_inf equal to it the bubble must not move.
    b = SphericalBubbleConfig(R0=10e-6, equilibrium_pressure=1e6)
    s, _, R, _ = _run(b, LiquidConfig(), DrivingPressure(p0=1e6), 2e-6, n=10)
    assert np.max(np.abs(R - 10e-6)) < 1e-12
    prm = BubbleParams.from_case(b, LiquidConfig(), 1e6)
    assert prm.wall_pressure(10e-6, 0.0) == pytest.approx(1e6, rel=1e-12)


def _keller_miksis_reference(R0, p_gas0, k, pv, sigma, mu, rho, c, p_of_t, dp_of_t, t_eval, with_rate=True):
    """Textbook Keller-Miksis (Keller & Miksis 1980; Prosperetti & Lezzi 1986 form), written independently:

    (1 - R'/c) R R'' + 3/2 (1 - R'/(3c)) R'^2 = (1 + R'/c)(p_B - p_inf)/rho + R/(rho c) d(p_B - p_inf)/dt,
    p_B = p_g0 (R0/R)^(3k) + p_v - 2 sigma/R - 4 mu R'/R.  The equation is linear in R'': the residual is
    evaluated at R'' = 0 and 1 and solved, so no hand-rearranged coefficients are shared with gpucav.
    """
    from scipy.integrate import solve_ivp

    def residual(R, Rd, Rdd, t):
        pg = p_gas0 * (R0 / R) ** (3 * k)
        pB = pg + pv - 2 * sigma / R - 4 * mu * Rd / R
        dpB = -3 * k * pg * Rd / R + 2 * sigma * Rd / R**2 - 4 * mu * (Rdd / R - Rd**2 / R**2)
        dpi = dp_of_t(t) if with_rate else 0.0
        lhs = (1 - Rd / c) * R * Rdd + 1.5 * (1 - Rd / (3 * c)) * Rd**2
        return lhs - ((1 + Rd / c) * (pB - p_of_t(t)) / rho + R / (rho * c) * (dpB - dpi))

    def f(t, y):
        r0, r1 = residual(y[0], y[1], 0.0, t), residual(y[0], y[1], 1.0, t)
        return [y[1], -r0 / (r1 - r0)]

    sol = solve_ivp(f, (t_eval[0], t_eval[-1]), [R0, 0.0], method="DOP853", rtol=1e-12, atol=[1e-16, 1e-9],
                    t_eval=t_eval)
    return sol.y[0]


def test_keller_miksis_smooth_drive():
    # The cloud-collapse nucleus (R0 = 2 um in equilibrium at 1 bar) under p = p0 - 1.3 bar sin^2(pi t / 1.75 us):
    # growth to 1.87 R0 in tension, collapse to 0.53 R0, rebound.  gpucav's Keller-Herring with the
    # -R/(rho c) dp_inf/dt term (Radau, rtol 1e-9) against an independent DOP853 integration of textbook
    # Keller-Miksis at rtol 1e-12: they differ only by integration error (observed 4e-8 of R_max); the
    # tolerance 1e-6 of R_max is 25x that and 1e4x below the term's effect (1.35 % of R_max).
    b = SphericalBubbleConfig(model=BubbleModel.KELLER_HERRING, R0=2e-6, equilibrium_pressure=1e5)
    liquid = LiquidConfig()
    drv = DrivingPressure(kind=DriveKind.SINE_SQUARED, p0=1e5, amplitude=-1.3e5, t0=0.0, t1=1.75e-6)
    s, ts, R, _ = _run(b, liquid, drv, 3.5e-6, n=200)
    prm = s.prm
    from gpucav.driving import driving_pressure_rate
    args = (prm.R0, prm.p_gas0, prm.k, prm.p_vapor, prm.sigma, prm.mu, prm.rho, prm.c,
            lambda t: driving_pressure(drv, t), lambda t: driving_pressure_rate(drv, t), ts)
    R_km = _keller_miksis_reference(*args)
    R_kh = _keller_miksis_reference(*args, with_rate=False)
    err = np.max(np.abs(R - R_km)) / R_km.max()
    effect = np.max(np.abs(R_kh - R_km)) / R_km.max()
    assert R_km.max() > 1.8 * prm.R0 and R_km.min() < 0.6 * prm.R0  # growth, collapse and rebound
    assert err < 1e-6, err
    assert effect > 1e-2, effect  # the term moves R(t) by O(%): this test fails without it


def test_driving_pressure_rate_matches_finite_differences():
    # Analytic dp/dt of every smooth drive against a central difference (h = 1e-6 of the time scale:
    # truncation ~h^2 ~ 1e-12 relative, round-off ~eps/h ~ 1e-10): within 1e-6 relative.
    from gpucav.driving import driving_pressure_rate
    drives = [DrivingPressure(kind=DriveKind.SINE, p0=1e5, amplitude=3e4, frequency=2e5),
              DrivingPressure(kind=DriveKind.SINE_SQUARED, p0=1e5, amplitude=-1.3e5, t1=1.75e-6),
              DrivingPressure(kind=DriveKind.RAMP, p0=1e5, p1=3e5, t0=1e-6, t1=2e-6),
              DrivingPressure(kind=DriveKind.TABLE, table_t=(0.0, 1e-6, 3e-6), table_p=(1e5, 2e5, 0.5e5))]
    for drv in drives:
        T = 1.75e-6
        ts = np.linspace(0.05, 0.95, 19) * T * 1.13
        h = 1e-6 * T
        fd = (driving_pressure(drv, ts + h) - driving_pressure(drv, ts - h)) / (2 * h)
        an = driving_pressure_rate(drv, ts)
        scale = np.max(np.abs(an))
        assert np.max(np.abs(fd - an)) < 1e-6 * scale, drv.kind
    assert driving_pressure_rate(DrivingPressure(kind=DriveKind.STEP, p0=1e6, p1=1e5), 1e-6) == 0.0
