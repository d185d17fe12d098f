"""Conservation on closed domains, interface equilibrium, float32, blow-up detection."""
import numpy as np
import pytest

from test_fluid_helpers import AIR, WATER_TILLOTSON
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, Ellipsoid, FluidConfig, Geometry,
                                  InitialConfig, Layer, RegionState)
from gpucav.fluid.solver import FluidSolver, advance

PERIODIC = BoundaryConfig(x_lo=Boundary.PERIODIC, x_hi=Boundary.PERIODIC, y_lo=Boundary.PERIODIC,
                          y_hi=Boundary.PERIODIC)


def _bubble_2d(boundaries, geometry=Geometry.PLANAR_2D, velocity=(150.0, -80.0), n=24):
    L = 1e-3
    lo = 0.0 if geometry == Geometry.AXISYMMETRIC else -L
    return FluidConfig(
        geometry=geometry, axes=(AxisConfig(lo, L, n), AxisConfig(-L, L, n)), materials=(WATER_TILLOTSON, AIR),
        boundaries=boundaries,
        initial=InitialConfig(background=RegionState(0, 1.0e5, None, velocity),
                              bubbles=(Ellipsoid((0.0, 0.0, 0.0), (0.4e-3, 0.3e-3, 0.3e-3),
                                                 RegionState(1, 2.0e6, 20.0, (0.0, 0.0)), smoothing=1.0),)))


def _run_steps(s, st, steps, cfl=0.5):
    other = s.new_state()
    for _ in range(steps):
        s.step(st, other, s.max_dt(cfl))
        st, other = other, st
    return st


def test_periodic_2d_conserves_mass_momentum_energy_to_roundoff():
    """A moving, over-pressured gas ellipse in Tillotson water, periodic box, 30 steps:
    every material mass, both momenta and total energy change by < 1e-12 relative (round-off of
    ~1e3 cells x 60 stages), with no positivity floor acting."""
    s = FluidSolver(_bubble_2d(PERIODIC))
    st = s.initial_state()
    before = s.totals(st)
    st = _run_steps(s, st, 30)
    after = s.totals(st)
    n = s.nmat
    cons = list(range(n, 2 * n)) + [3 * n, 3 * n + 1, 3 * n + 2]
    scale = np.abs(before)
    scale[3 * n:3 * n + 2] = np.abs(before[n:2 * n]).sum() * 150.0  # momentum scale: total mass x speed
    rel = np.abs(after[cons] - before[cons]) / scale[cons]
    assert np.all(rel < 1e-12), rel
    c = s.counter_values()
    assert c["pressure_floor"] == 0 and c["mass_floor"] == 0 and c["relax_not_converged"] == 0


def test_axisymmetric_walls_conserve_mass_and_energy():
    """Axis + walls around a bursting gas bubble (r-z): mass of each material and total energy
    (volume r dr dz weighted) conserved to < 1e-12 relative; radial momentum is not conserved (hoop term)."""
    b = BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.WALL, y_lo=Boundary.WALL, y_hi=Boundary.WALL)
    s = FluidSolver(_bubble_2d(b, Geometry.AXISYMMETRIC, velocity=(0.0, 0.0)))
    st = s.initial_state()
    before = s.totals(st)
    st = _run_steps(s, st, 30)
    after = s.totals(st)
    n = s.nmat
    idx = list(range(n, 2 * n)) + [3 * n + 2]
    rel = np.abs(after[idx] - before[idx]) / np.abs(before[idx])
    assert np.all(rel < 1e-12), rel
    # z-momentum: the walls at z = -+L push symmetrically and the problem is symmetric in z: stays ~0
    assert abs(after[3 * n + 1]) < 1e-10 * before[n] * 100.0


def test_uniform_pressure_velocity_across_tillotson_gas_interface():
    """Issue 3: uniform p and u across Tillotson-water / gas interfaces stay uniform to 1e-6 relative
    after 1000 steps (periodic 1D, u = 100 m/s, gas density 1.2 vs water 1000)."""
    cfg = FluidConfig(axes=(AxisConfig(0, 1e-3, 60),), materials=(WATER_TILLOTSON, AIR),
                      boundaries=BoundaryConfig(x_lo=Boundary.PERIODIC, x_hi=Boundary.PERIODIC),
                      initial=InitialConfig(background=RegionState(0, 1e5, None, (100.0,)),
                                            layers=(Layer(0, 0.3e-3, 0.6e-3, RegionState(1, 1e5, 1.2, (100.0,))),)))
    s = FluidSolver(cfg)
    st = _run_steps(s, s.initial_state(), 1000)
    pr = s.primitives_numpy()
    assert np.ptp(pr["p"]) / 1e5 < 1e-6
    assert np.ptp(pr["u"]) / 100.0 < 1e-6


@pytest.mark.parametrize("thinc", [True, pytest.param(False, marks=pytest.mark.xfail(
    reason="plain MUSCL smears a 6-cell slab over ~13 cells in 10 widths: THINC is needed", strict=True))])
def test_gas_slab_advected_ten_widths_keeps_interface(thinc):
    """A gas slab 6 cells wide advected 10 widths (60 cells, periodic 40-cell box) at u = 400 m/s:
    both alpha = 1/2 crossings within 3 cells of their exact positions and each transition
    (0.01 < alpha < 0.99) at most 8 cells wide."""
    n, width = 40, 6
    L = 1e-3
    dx = L / n
    x0, x1 = 10 * dx, 16 * dx
    u = 400.0
    cfg = FluidConfig(axes=(AxisConfig(0, L, n),), materials=(WATER_TILLOTSON, AIR), thinc=thinc,
                      boundaries=BoundaryConfig(x_lo=Boundary.PERIODIC, x_hi=Boundary.PERIODIC),
                      initial=InitialConfig(background=RegionState(0, 1e5, None, (u,)),
                                            layers=(Layer(0, x0, x1, RegionState(1, 1e5, 1.2, (u,))),)))
    s = FluidSolver(cfg)
    t_end = 10 * width * dx / u
    st = advance(s, s.initial_state(), t_end, 0.6)
    a = s.primitives_numpy()["alpha"][1, 0, 0]
    x = s.grid.centers(0)
    shift = (u * t_end) % L
    for edge, rising in ((x0, True), (x1, False)):
        exact = (edge + shift) % L
        k = np.argmin(np.abs(((x - exact + L / 2) % L) - L / 2))
        win = np.arange(k - 6, k + 7) % n
        seg = a[win]
        up = (seg[:-1] < 0.5) & (seg[1:] >= 0.5) if rising else (seg[:-1] >= 0.5) & (seg[1:] < 0.5)
        j = np.nonzero(up)[0]
        assert len(j) == 1, seg
        j = int(j[0])
        xs = x[win[j]] + dx * (0.5 - seg[j]) / (seg[j + 1] - seg[j])
        assert abs(((xs - exact + L / 2) % L) - L / 2) < 3 * dx
        assert np.count_nonzero((seg > 0.01) & (seg < 0.99)) <= 8
    assert np.all(np.abs(s.primitives_numpy()["u"] - u) < 1e-6 * u)


def test_float32_matches_float64():
    """The same 1D water/air burst in float32 and float64: mean |dp| < 1e-3 of the pressure range and
    max |dp| < 5e-2 of it (round-off ~1e-7 is amplified by the stiff-EOS cancellation, ~1e3, and
    pointwise at fronts by limiter switches)."""
    cfg = FluidConfig(axes=(AxisConfig(0, 1e-3, 50),), materials=(WATER_TILLOTSON, AIR),
                      boundaries=BoundaryConfig(x_lo=Boundary.WALL, x_hi=Boundary.WALL),
                      initial=InitialConfig(background=RegionState(0, 1e5),
                                            layers=(Layer(0, 0.4e-3, 0.6e-3, RegionState(1, 5e6, 50.0)),)))
    res = {}
    for prec in ("float64", "float32"):
        s = FluidSolver(cfg, precision=prec)
        st = s.initial_state()
        other = s.new_state()
        for _ in range(40):
            s.step(st, other, 2.0e-9)
            st, other = other, st
        res[prec] = s.primitives_numpy()["p"].astype(np.float64)
    rng = np.ptp(res["float64"])
    assert rng > 1e5
    diff = np.abs(res["float32"] - res["float64"])
    assert np.mean(diff) < 1e-3 * rng and np.max(diff) < 5e-2 * rng, (np.mean(diff) / rng, np.max(diff) / rng)


def test_blow_up_is_located():
    """An over-large step makes the state non-physical; find_bad_cell names a cell, and the
    adapter turns that into gpucav.contracts.BlowUp (checked in test_fluid_module)."""
    cfg = FluidConfig(axes=(AxisConfig(0, 1e-3, 40),), materials=(WATER_TILLOTSON, AIR),
                      initial=InitialConfig(background=RegionState(0, 1e5),
                                            layers=(Layer(0, 0.5e-3, 1.0, RegionState(1, 1e9, 500.0)),)))
    s = FluidSolver(cfg)
    st = s.initial_state()
    assert s.find_bad_cell(st.q) is None
    other = s.new_state()
    for _ in range(5):
        s.step(st, other, 1e-6)  # ~1000x the CFL limit
        st, other = other, st
    assert s.find_bad_cell(st.q) is not None


@pytest.mark.slow
def test_gas_disc_advected_ten_diameters_keeps_interface():
    """Issue 3: a gas disc (diameter 8 cells) advected 10 diameters diagonally through a periodic
    40^2 box with THINC: the alpha = 1/2 contour stays within 3 cells of the exact circle."""
    n, L = 40, 1e-3
    dx = L / n
    D = 8 * dx
    u = 300.0
    cfg = FluidConfig(geometry=Geometry.PLANAR_2D, axes=(AxisConfig(0, L, n),) * 2, materials=(WATER_TILLOTSON, AIR),
                      thinc=True, boundaries=PERIODIC,
                      initial=InitialConfig(background=RegionState(0, 1e5, None, (u, u)),
                                            bubbles=(Ellipsoid((L / 2, L / 2, 0), (D / 2, D / 2, D / 2),
                                                               RegionState(1, 1e5, 1.2, (u, u))),)))
    s = FluidSolver(cfg)
    t_end = 10 * D / (np.sqrt(2) * u)
    advance(s, s.initial_state(), t_end, 0.5)
    a = s.primitives_numpy()["alpha"][1, 0]
    x, y, _ = s.grid.mesh()
    cx = (L / 2 + u * t_end) % L
    dxp = ((x[0] - cx + L / 2) % L) - L / 2
    dyp = ((y[0] - cx + L / 2) % L) - L / 2
    r = np.hypot(dxp, dyp)
    inside, outside = a > 0.5, a <= 0.5
    assert r[inside].max() < D / 2 + 3 * dx
    assert r[outside].min() > D / 2 - 3 * dx


def test_fused_stage_matches_split():
    """The one-launch stage (kernels/fluid/fused.py) and the split path (per-axis face-flux launches, then
    one update launch) give the same state to 1e-13 relative after 10 steps (2D, moving bubble, THINC)."""
    from dataclasses import replace

    cfg = replace(_bubble_2d(PERIODIC, n=16), thinc=True)
    out = []
    for fused in (True, False):
        s = FluidSolver(cfg)
        s.use_fused = fused
        st = s.initial_state()
        other = s.new_state()
        for _ in range(10):
            s.step(st, other, 2e-9)
            st, other = other, st
        out.append(s.grid.interior(st.q.numpy()))
    scale = np.abs(out[1]).max(axis=(1, 2, 3), keepdims=True) + 1e-300
    assert np.max(np.abs(out[0] - out[1]) / scale) < 1e-13
