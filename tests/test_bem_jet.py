"""Bubble collapse near a rigid wall: Kelvin impulse, jet direction, and Plesset & Chapman's jet speeds."""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from gpucav.bem.module import BemModule

ROOT = Path(__file__).resolve().parents[1]


def _case_module(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "cases" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _run(m: BemModule, t_end: float, until=None) -> None:
    t = 0.0
    while t < t_end and m.stop == "running":
        dt = m.max_dt(t)
        m.step(t, dt)
        t += dt
        if until is not None and until(m):
            return


def test_kelvin_impulse_matches_image_theory_far_from_wall():
    """Empty cavity from rest at h = 3 R0: I_z(t) vs the image-source (Bjerknes) force integral.

    A source of volume flux Q = 4 pi R^2 R' at height h feels its image's velocity Q / (16 pi h^2),
    hence F_z = -rho pi R^4 R'^2 / h^2 toward the wall; I_z = int F_z dt while the bubble collapses to
    0.4 R0.  Measured agreement 0.4 %; tolerance 2 %: neglected terms are O((R / 2h)^3) < 0.5 % plus the
    small deformation and the time differencing of R(t).
    """
    pc = _case_module("plesset_chapman")
    case = pc.make_case(**{"bem.standoff": 3.0 * pc.R0, "bem.node_count": 21}).checked()
    m = BemModule(case)
    _run(m, case.time.t_end, until=lambda mm: mm.history["R_eq"][-1] < 0.4 * pc.R0)
    h = {k: np.asarray(v) for k, v in m.history.items()}
    t, R = h["t"], h["R_eq"]
    Rdot = np.gradient(R, t)
    zc = np.array([3.0 * pc.R0] * len(t))  # centroid moves < 2 % of h over this interval (checked below)
    F = -case.liquid.density * np.pi * R ** 4 * Rdot ** 2 / zc ** 2
    I_theory = np.concatenate([[0.0], np.cumsum(0.5 * (F[1:] + F[:-1]) * np.diff(t))])
    assert h["kelvin_impulse_z"][-1] < 0  # toward the wall
    assert abs(h["kelvin_impulse_z"][-1] / I_theory[-1] - 1) < 0.02
    assert abs(m.solver.current().geo.centroid_z() / (3.0 * pc.R0) - 1) < 0.02
    # the far side (top pole) moves toward the wall faster than the near side moves up
    ev = m.solver.current()
    assert ev.uz[0] < 0 and abs(ev.uz[0]) > abs(ev.uz[-1])


@pytest.fixture(scope="module")
def pc_gamma_15():
    pc = _case_module("plesset_chapman")
    case = pc.make_case(**{"bem.node_count": 33, "bem.phi_step": 0.1, "bem.move_step": 0.3}).checked()
    m = BemModule(case)
    _run(m, case.time.t_end)
    u = math.sqrt((pc.P_INF - case.liquid.vapor_pressure) / case.liquid.density)
    return m, u, pc


def test_jet_forms_and_points_at_the_wall(pc_gamma_15):
    m, u, pc = pc_gamma_15
    h = {k: np.asarray(v) for k, v in m.history.items()}
    assert m.stop == "jet_impact"
    jet = h["jet_exists"] > 0
    assert jet.any()
    # once formed, the jet tip moves toward the wall (positive = toward the wall) and the gap closes
    assert np.all(h["jet_tip_velocity"][jet] > 0)
    assert h["jet_gap"][-1] < 0.01 * pc.R0
    # the bubble never touched the wall at this standoff
    assert h["wall_gap"].min() > 0.3 * pc.R0


def test_eq33_series_is_continuous_along_the_jet(pc_gamma_15):
    """Eq. 33 over both jet volumes is defined from the concave-pole onset on and varies smoothly.

    Before the disk-potential fix the rim-closed average jumped by 20-40 % between steps (fig03).  The
    volumes are bounded by spline roots, not node indices, so the series follows its trend (it rises
    from 93 to 192 m/s here, up to 3.6 % per step); the second difference, which a jump shows up in,
    is at most 1.1 % (reversed-curvature volume) and 0.6 % (rim) of the value, from the regridding every
    5 steps while the jet is young; tolerance 2 %.
    """
    m, u, _ = pc_gamma_15
    h = {k: np.asarray(v) for k, v in m.history.items()}
    assert math.isfinite(m.t_jet_concave) and m.t_jet_concave <= m.t_jet_formed
    for key in ("jet_velocity", "jet_velocity_rim"):
        v = h[key][h["t"] >= m.t_jet_formed]
        assert np.all(np.isfinite(v)) and np.all(v > 0), key
        wiggle = float(np.max(np.abs(np.diff(v, 2)) / v[1:-1]))  # departure from the local trend
        assert wiggle < 0.02, (key, wiggle)


# Plesset & Chapman (1971), J. Fluid Mech. 47:283: jet speed when the jet strikes the far side, for
# a collapse pressure of 1 atm in water: 130 m/s for the bubble initially touching the wall and
# 170 m/s for its centre 1.5 radii away, i.e. 12.9 and 16.9 sqrt(dp / rho) (values as quoted from the
# paper's abstract; see the BEM report for the provenance caveat).  A BEM with a wall image cannot
# start in contact, so gamma = 1 is represented by gamma = 1.05 (film 0.05 R0 thick).
PC_JET_SPEED = {1.05: 12.9, 1.5: 16.9}


def _speed_at_handoff(m, u):
    ho = m.handoff_state()
    assert ho is not None and m.stop == "jet_impact"
    assert min(m.history["wall_gap"]) > 0
    return ho.jet_tip_velocity / u


def test_plesset_chapman_jet_speed_gamma_15(pc_gamma_15):
    """Jet tip speed at the hand-off point (tip 5 % of R_max from the far side) within 15 % of P&C.

    Resolution (tools/bem_plesset_chapman_study.py): 17.20 / 16.73 sqrt(dp/rho) with 25 / 33 nodes
    against P&C's 16.9; 15 % is the brief's tolerance (the reference itself is a 1971 coarse computation).
    """
    m, u, _ = pc_gamma_15
    v = _speed_at_handoff(m, u)
    assert abs(v / PC_JET_SPEED[1.5] - 1) < 0.15, f"{v:.2f} vs {PC_JET_SPEED[1.5]}"


@pytest.mark.slow
@pytest.mark.parametrize("gamma", [1.05])
def test_plesset_chapman_jet_speed_near_contact(gamma):
    """As above for the bubble (almost) touching the wall; the thin film under it makes this run slower."""
    pc = _case_module("plesset_chapman")
    case = pc.make_case(**{"bem.standoff": gamma * pc.R0, "bem.node_count": 33, "bem.phi_step": 0.1,
                           "bem.move_step": 0.3}).checked()
    m = BemModule(case)
    _run(m, case.time.t_end)
    u = math.sqrt((pc.P_INF - case.liquid.vapor_pressure) / case.liquid.density)
    v = _speed_at_handoff(m, u)
    assert abs(v / PC_JET_SPEED[gamma] - 1) < 0.15, f"gamma={gamma}: {v:.2f} vs {PC_JET_SPEED[gamma]}"


# ------------------------------------------------------------------ eq. 33 on an exact potential
def _dimpled_bubble(n: int):
    """Involuted meridian (pole 0.5 below a sphere of radius 1, rim at r ~ 0.45) and the exact potential
    phi = 1 / |x - x_s| of a source inside it (harmonic in the liquid, no wall), with q = dphi/dn."""
    from gpucav.bem.meridian import Meridian

    th = np.linspace(0.0, np.pi, n)
    rho = 1.0 - 0.5 * np.exp(-(th / 0.35) ** 2)
    geo = Meridian(rho * np.sin(th), 3.0 + rho * np.cos(th))
    zs = 2.7

    def exact(r, z):
        d = np.sqrt(r * r + (z - zs) ** 2)
        return 1.0 / d, -r / d ** 3, -(z - zs) / d ** 3  # phi, u_r, u_z

    phi, ur, uz = exact(geo.r, geo.z)
    _, _, nr, nz, _ = geo.node_frame()
    return geo, phi, ur * nr + uz * nz, exact


def _direct_jet_average(geo, xe, exact, n=120):
    """-(1/V) int u_z dV over {r < r_e, z_surface(r) < z < z_e} by tensor Gauss quadrature (exact u_z)."""
    r_e, z_e = float(geo.sr(xe)), float(geo.sz(xe))
    xs = np.linspace(0.0, xe, 20001)
    rs, zs = geo.sr(xs), geo.sz(xs)
    assert np.all(np.diff(rs) > 0)  # r grows from the pole to the edge, so z_surface(r) is a function
    x, w = np.polynomial.legendre.leggauss(n)
    x, w = 0.5 * (x + 1), 0.5 * w
    rr = r_e * x[:, None]
    zb = np.interp(rr, rs, zs)
    zz = zb + (z_e - zb) * x[None, :]
    dv = 2 * np.pi * rr * r_e * w[:, None] * (z_e - zb) * w[None, :]
    return -float(np.sum(exact(rr, zz)[2] * dv) / np.sum(dv)), float(np.sum(dv))


def test_eq33_jet_average_matches_direct_volume_integral():
    """Gauss-theorem eq. 33 (disk + jet surface) vs a direct volume integral of the exact u_z.

    Both jet volumes (reversed-curvature edge, the paper's; rim) on the same spline surface, so only
    the boundary-integral potential on the closing disk and the linear phi on the surface differ from
    exact.  Measured (rim / curvature edge): 1.0e-3 / 1.1e-2 at 33 nodes, 3.5e-4 / 2.4e-3 at 65,
    6.9e-5 / 6.7e-4 at 129 (second order); tolerance 0.5 % at 65 nodes.
    """
    from gpucav.bem.jet import jet_state, jet_volume_average, total_curvature

    geo, phi, q, exact = _dimpled_bubble(65)
    js = jet_state(geo, 0.0, 0.02, 1.0)
    assert js.exists and js.concave
    assert 0 < js.edge_xi < js.rim_xi
    assert abs(float(total_curvature(geo, js.edge_xi))) < 1e-6  # the edge is a zero of the mean curvature
    for xe in (js.edge_xi, js.rim_xi):
        v, vol = jet_volume_average(geo, phi, q, xe, wall=False, n_gauss=6)
        v_ref, vol_ref = _direct_jet_average(geo, xe, exact)
        assert vol == pytest.approx(vol_ref, rel=1e-6)
        assert v == pytest.approx(v_ref, rel=5e-3)


def test_field_potential_next_to_the_surface():
    """The near-singular quadrature is centred on the true closest point (Newton on the spline).

    Points 1e-4 .. 1e-1 element lengths off the surface above local parameters 0.53 and 0.97 of an
    element: before the fix (grading about the nearest of 9 samples) the potential was off by up to
    87 %; now the error is the discretisation error of the surface data (measured <= 1.2e-3 at 65
    nodes, the same as far from the surface).  Tolerance 2e-3.
    """
    from gpucav.bem.meridian import field_potential

    geo, phi, q, exact = _dimpled_bubble(65)
    for el in (3, 10, 20):
        for tloc in (0.53, 0.97):
            xi = geo.xi[el] + tloc * geo.seg[el]
            _, _, nr, nz, _ = geo.eval(xi)
            d = np.array([1e-4, 1e-3, 1e-2, 1e-1]) * geo.seg[el]
            pr, pz = geo.sr(xi) + d * nr, geo.sz(xi) + d * nz
            got = field_potential(geo, phi, q, pr, pz, wall=False, n_gauss=6)
            assert np.max(np.abs(got / exact(pr, pz)[0] - 1)) < 2e-3, (el, tloc)


@pytest.mark.slow
def test_fig03_jet_history_regression():
    """cases/fig03_bem_jet.py (65 nodes) to its hand-off: the values measured with this code (2026-12-14).

    Paper (Figs. 2-4): R_max ~27 um, eq. 33 jet velocity ~15 m/s at onset rising to ~45 m/s at impact.
    Ours: R_max 25.86 um (free-field Rayleigh-Plesset with the same gas, k = 1.4: 25.89 um); the far
    pole passes 15 and 45 m/s at 5.62 and 6.00 us while still convex; the jet forms at 6.057 us with
    eq. 33 (reversed-curvature volume) 60.6 m/s, peaks at 71.6 and is 56.0 m/s at the hand-off
    (6.387 us; rim-closed volume 49.7 m/s, tip 74.7 m/s), so Fig. 4's slow start is not reproduced.
    Tolerances: 0.5 % on R_max and times, 2 % on speeds (regression, not a paper comparison).
    """
    from gpucav.cases import load_module

    case = load_module("fig03_bem_jet").make_case().checked()
    m = BemModule(case)
    _run(m, case.time.t_end)
    s = m.summary({})
    assert m.stop == "handoff"
    assert s["bem_R_max"][0] == pytest.approx(25.86e-6, rel=5e-3)
    assert s["bem_t_handoff"][0] == pytest.approx(6.387e-6, rel=5e-3)
    assert s["bem_t_jet_concave"][0] == pytest.approx(6.057e-6, rel=5e-3)
    assert s["bem_jet_velocity_first"][0] == pytest.approx(60.6, rel=0.02)
    assert s["bem_jet_velocity_max"][0] == pytest.approx(71.6, rel=0.02)
    assert s["bem_jet_velocity_handoff"][0] == pytest.approx(56.0, rel=0.02)
    assert s["bem_jet_velocity_rim_handoff"][0] == pytest.approx(49.7, rel=0.02)
    assert s["bem_jet_tip_velocity_handoff"][0] == pytest.approx(74.7, rel=0.02)
    assert s["bem_min_wall_gap"][0] > 0.4e-6
