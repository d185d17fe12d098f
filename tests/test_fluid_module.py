"""The fluid adapter through gpucav.simulation: cases, summary, restart, wall loads, blow-up."""
import math

import numpy as np
import pytest

from gpucav import cases
from gpucav.contracts import BlowUp, WallLoad
from gpucav.device import select
from gpucav.simulation import build_simulation

AXES_2D = '[{"lo":0,"hi":%g,"cells":%d,"stretch":%g},{"lo":0,"hi":%g,"cells":%d,"stretch":%g}]'


def _sim(name, params=None, **sets):
    case = cases.build(name, {k.replace("__", "."): v for k, v in sets.items()}, params).checked()
    return build_simulation(case, select("cpu"))


def test_shock_tube_case_summary():
    """The issue's tube (stiffened water | air) on 200 cells against solve_problem's exact solution.

    Measured (2026-12-14): u_star +0.11%, p_star -5.8%, L1(rho) = 0.0070.  u* is a robust plateau value
    (1%); p* is a small difference of ~1e9 Pa energies (p_inf = 6e8) and is biased low on a coarse grid:
    test_fluid_riemann holds it to 5% on 400 cells, here on half the cells the bound is 7% (measured
    -5.8%).  L1(rho) scales ~1/N at the discontinuities: < 0.01 (test_fluid_riemann's 400-cell bound,
    measured 0.0070 here)."""
    sim = _sim("shock_tube_water_air", fluid__axes='[{"lo":0,"hi":1,"cells":200}]', output__samples="5")
    sim.advance()
    s = sim.summary()
    assert s["u_star"][0] == pytest.approx(s["u_star_exact"][0], rel=0.01)
    assert s["p_star"][0] == pytest.approx(s["p_star_exact"][0], rel=0.07)
    assert s["L1_density_error"][0] < 0.01


def test_restart_reproduces_uninterrupted_run():
    a = _sim("sod", fluid__axes='[{"lo":0,"hi":1,"cells":60}]', time__t_end="0.05", output__samples="3")
    a.advance()
    b = _sim("sod", fluid__axes='[{"lo":0,"hi":1,"cells":60}]', time__t_end="0.05", output__samples="3")
    b.advance(0.025)  # a sample time, where the uninterrupted run also ends a step
    state = b.state_dict()
    c = _sim("sod", fluid__axes='[{"lo":0,"hi":1,"cells":60}]', time__t_end="0.05", output__samples="3")
    c.load_state_dict(state)
    c.advance()
    np.testing.assert_array_equal(c.modules[0].state.q.numpy(), a.modules[0].state.q.numpy())


def test_blow_up_raises_with_location():
    sim = _sim("sod", fluid__axes='[{"lo":0,"hi":1,"cells":40}]', time__t_end="0.05")
    fluid = sim.modules[0]
    with pytest.raises(BlowUp) as info:
        for _ in range(20):
            fluid.step(fluid.state.t, 0.2)  # ~50x the CFL limit
    assert "cell" in info.value.where and info.value.step > 0


def test_fig07_stand_in_wall_loads_and_volume():
    """Coarse smoke run of the wall case: the stand-in bubble has the R_max = 2 mm sphere's volume (2% at
    24^2 cells), the wall map is an axisymmetric WallLoad on the r centres.

    0.5 us is far shorter than the ~18 us Rayleigh collapse time (0.915 R sqrt(rho/dp)), so nothing raises
    the wall pressure above the 10 MPa ambient: the peak is the initial value (measured 10 MPa to 2e-16).
    Meanwhile the 0.1 mm liquid layer between the 2.34 kPa bubble and the wall unloads (transit ~70 ns at
    ~1500 m/s): the wall pressure on the axis falls to 0.39 MPa (measured); asserted < 1 MPa."""
    sim = _sim("fig07_strong_collapse_wall", ["start=stand_in"], fluid__axes=AXES_2D % (8e-3, 24, 3.0, 8e-3, 24, 3.0),
               time__t_end="5e-7", output__samples="3")
    fluid = sim.modules[0]
    assert fluid.equivalent_radius() == pytest.approx(2e-3, rel=0.02)
    sim.advance()
    load = fluid.wall_pressure()
    assert isinstance(load, WallLoad) and load.geometry == "axisymmetric"
    assert load.pressure.shape == (24,) and len(load.coords) == 1
    s = sim.summary()
    assert s["peak_wall_pressure"][0] == pytest.approx(10e6, rel=1e-9)
    assert load.pressure[0] < 1e6  # the layer under the bubble has unloaded
    assert s["fluid_pressure_floor_count"][0] == 0.0
    fluid.set_wall_velocity(np.zeros(24))


@pytest.mark.parametrize("name", ["rayleigh_collapse_compressible", "fig18_bubble_pressure_field"])
def test_bubble_cases_smoke(name):
    """Tiny versions run, keep the bubble volume (R_eq within 3% of R0 at t = 0 on 24^2 cells) and stay finite."""
    from gpucav.cases import build

    R0 = build(name).bubble.R0
    sim = _sim(name, fluid__axes=AXES_2D % (20 * R0, 24, 2.0, 20 * R0, 24, 2.0), time__t_end="2e-8",
               output__samples="2")
    fluid = sim.modules[0]
    assert fluid.equivalent_radius() == pytest.approx(R0, rel=0.03)
    sim.advance()
    assert math.isfinite(sim.summary()["fluid_p_max"][0])


def test_all_fluid_cases_validate():
    for name in ("shock_tube_water_air", "sod", "rayleigh_collapse_compressible", "fig18_bubble_pressure_field",
                 "fig07_strong_collapse_wall"):
        case = cases.build(name)
        assert case.validate() == [], name


def test_fluid_plots_of_a_run_without_fluid_samples(tmp_path):
    # A linked run (fig32_35_coupled) that ends before its BEM hand-off has a series (the BEM's) but no fluid
    # keys: the fluid's plots skipped what it lacks instead of failing with KeyError 'fluid_R_eq' (which stopped
    # the run after its summary).  Here: a gas-in-liquid r-z case, its plots fed a series holding only t.
    sim = _sim("rayleigh_collapse_compressible", fluid__axes__0__cells=16, fluid__axes__1__cells=16)
    files = sim.fluid.plots(tmp_path, {"t": np.array([0.0, 1e-9, 2e-9])})
    assert not (tmp_path / "fluid_radius.png").exists()
    assert all(p.exists() for p in files)
