"""3D panel BEM vs the axisymmetric BEM on the fig03 bubble (paper Figs. 3-4).

R0 = 10 um nucleus in equilibrium at 1 MPa (gas 1 MPa + 2 sigma/R0, no vapour),
ambient 0.1 MPa from t = 0, centre 25 um above the wall. Both solvers run to
jet "impact", taken as the jet tip reaching 5% of R_max from the far bubble
side (the hand-off point of issue 5). Requirements (issue 5): equivalent
radius within 2% of R_max over the run, jet impact time and jet impact speed
within 5%. Like is compared with like: in both solvers the jet speed is the
speed of the tip node (on the axis), averaged over the final approach (gap
from 25% to 5% of R_max).

The axisymmetric reference is itself resolution dependent in the jet speed
(65 / 97 / 129 meridian nodes: approach speed 76.2 / 71.9 / 71.1 m/s; R_max
25.665 um and impact time 6.278-6.280 us at all three), so the 129-node values
are the reference (stored below for the fast test, recomputed live in the slow one).

Measured 3D (curved six-node panels, scale-free quadric fits; 2026-12-14):
  162 nodes (f=4): R_eq within 0.5% of R_max, impact 6.2858 us (+0.1%),
                   approach speed 62.8 m/s (-11.6%)
  362 nodes (f=6): R_eq within 0.33% of R_max, impact 6.2699 us (-0.15%),
                   approach speed 70.7 m/s (-0.5%), final tip speed 69.7 m/s (405 steps)
Before the fixes (flat panels; curvature and gradients of the quadric fits
damped by a regularisation that was not scale-free) the 362-node run gave
63.4 m/s and a 65-node reference 76.2 m/s, the "-17%" of the earlier xfail.
"""
from __future__ import annotations

import numpy as np
import pytest

from gpucav.bem.panel3d import Bem3DSolver

R0, ZC, RHO, SIGMA, K, PA = 10e-6, 25e-6, 998.0, 0.072, 1.4, 0.1e6
PG0 = 1e6 + 2 * SIGMA / R0
IMPACT_FRACTION = 0.05

# axisymmetric solver, 129 meridian nodes (run_axisymmetric(129), ~300 s CPU), at commit 711ad87
AXI_T = np.array([0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 5.5, 6.0, 6.2]) * 1e-6  # [s]
AXI_R = np.array([14.627, 19.06, 23.935, 25.625, 24.872, 21.464, 18.415, 14.229, 12.518]) * 1e-6  # R_eq [m]
AXI_R_MAX, AXI_T_IMPACT, AXI_APPROACH = 25.665e-6, 6.2793e-6, 71.07  # [m], [s], [m/s]


def run_axisymmetric(node_count: int = 129):
    axisym = pytest.importorskip("gpucav.bem.axisym")
    jetmod = pytest.importorskip("gpucav.bem.jet")
    ph = axisym.BubblePhysics(rho=RHO, sigma=SIGMA, p_vapor=0.0, p_gas0=PG0, V0=4 / 3 * np.pi * R0**3, k=K,
                              wall=True, u_ref=np.sqrt(PA / RHO))
    b = axisym.AxisymmetricBubble.sphere(R0, ZC, node_count, ph, lambda t: PA)
    t, r, r_max, jets = [], [], 0.0, []
    while b.t < 8e-6:
        ev = b.current()
        req = b.equivalent_radius(ev)
        r_max = max(r_max, req)
        t.append(b.t)
        r.append(req)
        js = jetmod.jet_state(ev.geo, ev.uz[0], 0.02, req)
        if js.exists:
            jets.append((js.gap / r_max, js.tip_velocity))
        if js.exists and js.gap < IMPACT_FRACTION * r_max:
            return np.array(t), np.array(r), b.t, js.tip_velocity, np.array(jets)
        b.rk4(b.stable_dt(ev))
    raise AssertionError("axisymmetric run reached no jet impact")


def run_3d(mesh_frequency: int = 4, **kw):
    s = Bem3DSolver(R0=R0, centre=(0.0, 0.0, ZC), wall=True, p_gas0=PG0, p_inf=lambda t: PA, polytropic_k=K,
                    surface_tension=SIGMA, rho=RHO, mesh_frequency=mesh_frequency, cfl=0.2, **kw)
    t, r, r_max, jets = [0.0], [s.equivalent_radius()], s.equivalent_radius(), []
    while s.t < 8e-6:
        s.step(s.max_dt())
        t.append(s.t)
        r.append(s.equivalent_radius())
        r_max = max(r_max, r[-1])
        jet = s.jet() if s.t > t[int(np.argmax(r))] else None
        if jet is not None and np.isfinite(jet.gap):
            jets.append((jet.gap / r_max, -jet.tip_velocity[2]))
        if jet is not None and jet.gap < IMPACT_FRACTION * r_max:
            return np.array(t), np.array(r), s.t, -jet.tip_velocity[2], np.array(jets)
    raise AssertionError("3D run reached no jet impact")


def approach_speed(jets: np.ndarray) -> float:
    """Mean tip speed while the tip-to-far-side gap goes from 25% to 5% of R_max."""
    sel = (jets[:, 0] <= 0.25) & (jets[:, 0] >= IMPACT_FRACTION * 0.999)
    return float(jets[sel, 1].mean())


@pytest.fixture(scope="module")
def run_f4():
    return run_3d(4)


@pytest.mark.slow  # ~3-6 min of the CI's 2 cores (the largest single item of `make test`); `make test-all` runs it
def test_fig03_162_nodes_against_the_axisymmetric_reference(run_f4):
    """162 nodes vs the stored 129-node axisymmetric run. Measured: R_eq 0.5% of R_max at the table
    times, R_max 0.0%, impact time +0.1%, approach speed -11.6% (the jet tip needs more nodes; see the
    slow test). Asserted: the issue's 2% and 5% on radius and impact time; 15% on the jet speed as
    a regression bound."""
    t3, r3, t_imp, _, jets = run_f4
    err_r = np.abs(np.interp(AXI_T, t3, r3) - AXI_R).max() / AXI_R_MAX
    print(f"R err {err_r:.2%}, R_max {r3.max():.4e}, impact {t_imp:.4e} s, approach {approach_speed(jets):.1f} m/s")
    assert err_r < 0.02
    assert abs(r3.max() - AXI_R_MAX) < 0.02 * AXI_R_MAX
    assert abs(t_imp - AXI_T_IMPACT) < 0.05 * AXI_T_IMPACT
    assert abs(approach_speed(jets) - AXI_APPROACH) < 0.15 * AXI_APPROACH


@pytest.fixture(scope="module")
def fig03_runs_fine():
    return run_axisymmetric(129), run_3d(6)


@pytest.mark.slow
def test_fig03_362_nodes_radius_and_impact_time_agree(fig03_runs_fine):
    """Live runs, 129-node meridian vs 362 nodes (~300 s + ~440 s CPU). Measured R_eq 0.33% of R_max,
    impact time -0.15%."""
    (ta, ra, t_imp_a, v_a, jet_a), (t3, r3, t_imp_3, v_3, jet_3) = fig03_runs_fine
    common = t3 <= min(ta[-1], t3[-1])
    err_r = np.abs(r3[common] - np.interp(t3[common], ta, ra)).max() / ra.max()
    print(f"axisymmetric: impact {t_imp_a:.4e} s, tip {v_a:.1f} m/s (approach mean {approach_speed(jet_a):.1f})")
    print(f"3D:           impact {t_imp_3:.4e} s, tip {v_3:.1f} m/s (approach mean {approach_speed(jet_3):.1f}), "
          f"R err {err_r:.3%}")
    assert err_r < 0.02
    assert abs(t_imp_3 - t_imp_a) < 0.05 * t_imp_a



@pytest.mark.slow
def test_fig03_362_nodes_jet_impact_speed_agrees(fig03_runs_fine):
    """Approach-mean tip speed: measured 70.7 m/s (3D) vs 71.1 m/s (axisymmetric), -0.5%."""
    (_, _, _, _, jet_a), (_, _, _, _, jet_3) = fig03_runs_fine
    va, v3 = approach_speed(jet_a), approach_speed(jet_3)
    assert abs(v3 - va) < 0.05 * va
