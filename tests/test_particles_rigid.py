"""Rigid-body core (gpucav/particles/rigid.py) against exact answers: eq. 23 sliding, torque-free motion,
contact without interpenetration, adhesion pull-off."""
import math

import numpy as np

from gpucav.particles.rigid import (ContactParams, RigidBodies, friction_coefficient, mass_properties,
                                    pull_off_force, quat_from_rotvec, rotation_angle)


def _contact(**kw):
    d = dict(stiffness=1e4, damping_ratio=0.7, tangential_ratio=0.5, mu_s=0.2, mu_k=0.1, beta=1.0, pull_off=(0.0,),
             dt_factor=0.05)
    d.update(kw)
    return ContactParams(**d)


def test_block_sliding_on_incline_matches_eq23_analytic():
    """A 1 cm cube on a 30 degree incline (gravity tilted, wall z = 0): m dv/dt = m g (sin t - mu(v) cos t) with
    mu(v) = mu_k + (mu_s - mu_k) exp(-beta v) has v(t) = ln((b + (a - b) e^{a beta t}) / a) / beta, a = g (sin t -
    mu_k cos t), b = g (mu_s - mu_k) cos t, and x(t) its integral (quadrature).  Tolerance 0.5 % on v and x at
    t = 0.4 s: the penalty spring's onset transient (~ms) and first-order steps (dt = 0.1 sqrt(m/k))."""
    th, g = math.radians(30.0), 9.81
    a_edge = 0.01
    p = mass_properties("cube", a_edge, 2500.0)
    k = 1e3
    delta0 = p.mass * g * math.cos(th) / (4 * k)  # static penetration shared by 4 corners
    b = RigidBodies([p], [[0, 0, 0.5 * a_edge - delta0]], [[0, 0, 0]], [[1, 0, 0, 0]], [[0, 0, 0]],
                    contact=_contact(stiffness=k, dt_factor=0.1), gravity=(g * math.sin(th), 0.0, -g * math.cos(th)))
    T = 0.4
    h = b.step_dt()
    n = int(math.ceil(T / h))
    for _ in range(n):
        b.step(T / n)
    A = g * (math.sin(th) - 0.1 * math.cos(th))
    B = g * 0.1 * math.cos(th)
    v_exact = lambda t: np.log((B + (A - B) * np.exp(A * t)) / A)  # noqa: E731  (beta = 1 s/m)
    ts = np.linspace(0, T, 4001)
    x_exact = np.trapezoid(v_exact(ts), ts)
    assert abs(b.v[0, 0] - v_exact(T)) / v_exact(T) < 5e-3
    assert abs(b.x[0, 0] - x_exact) / x_exact < 5e-3
    assert b.sliding[0] and abs(b.x[0, 2] - (0.5 * a_edge - delta0)) < 0.01 * a_edge  # stays on the wall
    # below the friction angle (tan 10 deg = 0.176 < mu_s) it sticks: after the sudden-loading transient
    # (which may slip a few spring deflections) the block does not move: |dx| < 1e-6 spring deflections
    th2 = math.radians(10.0)
    b2 = RigidBodies([p], [[0, 0, 0.5 * a_edge - delta0]], [[0, 0, 0]], [[1, 0, 0, 0]], [[0, 0, 0]],
                     contact=_contact(stiffness=k, dt_factor=0.1), gravity=(g * math.sin(th2), 0.0, -g * math.cos(th2)))
    for _ in range(500):
        b2.step(h)
    x_mid = b2.x[0, 0]
    for _ in range(500):
        b2.step(h)
    spring = p.mass * g * math.sin(th2) / (4 * 0.5 * k)  # static tangential spring deflection
    assert abs(b2.x[0, 0] - x_mid) < 1e-6 * spring and abs(b2.x[0, 0]) < 5 * spring
    assert not b2.sliding[0] and b2.contacts[0] == 4
    assert friction_coefficient(np.array([0.0, 1.0]), 0.2, 0.1, 1.0) == pytest_approx([0.2, 0.1 + 0.1 / math.e])


def pytest_approx(v):
    import pytest
    return pytest.approx(v, rel=1e-12)


def test_torque_free_body_conserves_energy_and_angular_momentum():
    """Asymmetric free body (I = 1, 2, 3) spinning near its intermediate axis (the tumbling case): H exactly
    (1e-12, it is only summed) and energy to 1e-7 over ~3 tumbling periods with 2000 steps (RK4 orientation)."""
    from gpucav.particles.rigid import MassProperties
    p = MassProperties(1.0, np.array([1.0, 2.0, 3.0]), np.zeros((0, 3)), 0.1, 1.0)
    b = RigidBodies([p], [[0, 0, 0]], [[0.1, 0, 0]], quat_from_rotvec([0.1, 0.2, 0.3])[None], [[0.05, 1.0, 0.05]],
                    contact=None)
    H0, E0 = b.L.copy(), b.kinetic_energy()[0]
    for _ in range(2000):
        b.step(15e-3)
    assert np.abs(b.L - H0).max() < 1e-12 * np.abs(H0).max()
    assert abs(b.kinetic_energy()[0] - E0) / E0 < 1e-7
    assert rotation_angle(b.q, b.q0)[0] > 0.5  # it did tumble


def test_sphere_resting_and_adhesion_pull_off():
    """A 10 um sphere on the wall: settles at delta = (m g) / k (no interpenetration beyond it, 1 %); with DMT
    adhesion W = 0.05 J/m^2 a slowly ramped pull of 0.95 F_po keeps it on the wall and 1.05 F_po lifts it (F_po = 2 pi W R)."""
    p = mass_properties("sphere", 10e-6, 2500.0)
    R = 5e-6
    f_po = pull_off_force("dmt", 0.05, R)
    assert f_po == 2 * math.pi * 0.05 * R
    for frac, lifted in ((0.95, False), (1.05, True)):
        b = RigidBodies([p], [[0, 0, R]], [[0, 0, 0]], [[1, 0, 0, 0]], [[0, 0, 0]],
                        contact=_contact(stiffness=100.0, pull_off=(f_po,)), gravity=(0, 0, -9.81))
        for _ in range(1500):
            b.step(b.step_dt())
        if frac == 0.95:
            delta = (p.mass * 9.81 + f_po) / 100.0
            assert abs((R - b.x[0, 2]) - delta) / delta < 1e-2
        for i in range(2000):  # pull ramped up over 1500 steps (quasi-static) then held
            Fz = np.array([[0, 0, frac * f_po * min(1.0, i / 1500) + p.mass * 9.81]])
            b.step(b.step_dt(), Fz)
        assert (b.lowest_gap()[0] > 1e-9) == lifted
