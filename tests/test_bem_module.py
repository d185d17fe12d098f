"""BEM adapter contract: restart reproduces the uninterrupted run; outputs (VTK, plots, hand-off) work."""
from __future__ import annotations

import numpy as np
import pytest

from gpucav.bem.adapter import make_module
from gpucav.bem.options import BemConfig
from gpucav.config import Case, DriveKind, DrivingPressure, TimeConfig
from gpucav.schema import ConfigError


def _case():
    drv = DrivingPressure(kind=DriveKind.STEP, p0=1.0e6, p1=1.0e5, t0=0.0)
    return Case(name="bem_small", time=TimeConfig(t_end=2e-6), driving=drv,
                bem=BemConfig(R0=10e-6, standoff=15e-6, node_count=17, smooth_every=3, regrid_every=3,
                              contour_every=4, wall_probe_radii=(0.0, 5e-6))).checked()


def _advance(m, t, n):
    for _ in range(n):
        dt = m.max_dt(t)
        m.step(t, dt)
        t += dt
    return t


def test_restart_reproduces_run_bit_for_bit():
    case = _case()
    a = make_module(case)
    t = _advance(a, 0.0, 7)
    state = {k: np.array(v, copy=True) for k, v in a.state_dict().items()}
    t_end = _advance(a, t, 6)
    b = make_module(case)
    b.load_state_dict(state)
    t_b = _advance(b, t, 6)
    assert t_b == t_end
    for k in ("r", "z", "phi"):
        np.testing.assert_array_equal(getattr(a.solver, k), getattr(b.solver, k))
    assert a.sample(t_end) == b.sample(t_end) or all(
        (x == y) or (np.isnan(x) and np.isnan(y)) for x, y in zip(a.sample(t_end).values(), b.sample(t_end).values()))


def test_outputs_vtk_plots_and_handoff(tmp_path):
    case = _case()
    m = make_module(case)
    t = _advance(m, 0.0, 9)
    s = m.sample(t)
    assert set(m.units) >= set(s)
    # the wall pressure probe under the bubble gives a finite value
    assert np.isfinite(s["p_wall"]) and s["R_eq"] > 10e-6
    ds = m.vtk_datasets(t)["bem_surface"]
    assert ds.n_points > 100 and "phi" in ds.point_data
    paths = m.plots(tmp_path, {})
    assert paths
    assert all(p.exists() and p.stat().st_size > 1000 for p in paths)
    ho = m.handoff_state(now=True)
    assert ho.r[0] == 0.0 and ho.r[-1] == 0.0
    ur, uz, p = ho.field(np.array([[0.0, ho.z[0] + 2e-6], [20e-6, 1e-6]]))
    assert uz[0] > 0  # growing bubble pushes the liquid above it upward
    assert np.all(np.isfinite(p))
    summ = m.summary({})
    assert summ["bem_R_max"][1] == "m" and summ["bem_min_wall_gap"][0] > 0


def test_case_smoke_runs():
    """Each BEM case validates and takes a few steps (coarse mesh)."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "cases"
    for name in ("fig03_bem_jet", "fig31_weak_bubble_wall", "plesset_chapman"):
        spec = importlib.util.spec_from_file_location(name, root / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        assert mod.DESCRIPTION
        case = mod.make_case(**{"bem.node_count": 13}).checked()
        m = make_module(case)
        t = _advance(m, 0.0, 3)
        s = m.sample(t)
        assert t > 0 and np.isfinite(s["R_eq"]) and s["bem_stop"] == 0.0, name
        with pytest.raises(ConfigError, match=r"bem\.node_cout: unknown field.*did you mean 'node_count'"):
            mod.make_case(**{"bem.node_cout": 13})


@pytest.mark.slow
def test_three_d_geometry_runs_through_the_same_contract():
    """geometry = '3d' builds the panel solver's adapter (Warp kernels compile on first use: slow)."""
    from gpucav.bem.options import BemGeometry, ShearFlowConfig

    case = _case().replace(bem=BemConfig(geometry=BemGeometry.THREE_D, R0=10e-6, standoff=25e-6,
                                         mesh_frequency=2, wall_probe_radii=(0.0,),
                                         shear=ShearFlowConfig(edge_velocity=5.0, thickness=10e-6)))
    assert case.validate() == []
    m = make_module(case)
    t = _advance(m, 0.0, 2)
    s = m.sample(t)
    assert s["R_eq"] > 0.9e-5 and np.isfinite(s["p_wall"])  # coarse polyhedron: inscribed volume
    assert m.vtk_datasets(t)["bem_surface"].n_points == 42


def test_handoff_survives_a_restart():
    case = _case()
    a = make_module(case)
    t = _advance(a, 0.0, 4)
    assert not a.handoff_ready()
    # BemModule has no public way to fire the trigger (it fires inside step() once a jet exists and its
    # gap is below handoff_fraction * R_max, which this 4-step growth run never reaches): set it directly
    a._handoff = a.handoff_state(now=True)  # as if the trigger had fired here
    b = make_module(case)
    b.load_state_dict(a.state_dict())
    assert b.handoff_ready()
    pts = np.array([[0.0, a.solver.z[0] + 3e-6], [15e-6, 20e-6]])
    for x, y in zip(a.handoff_state().field(pts), b.handoff_state().field(pts)):
        np.testing.assert_allclose(x, y, rtol=1e-10)
    assert b.handoff_state().t == a.handoff_state().t == pytest.approx(t, rel=1e-12)
