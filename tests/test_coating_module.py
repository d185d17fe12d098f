"""Coating module plumbing: config validation, adapter, coupling interface, restart,
failure accounting, outputs and case smoke runs (CPU, float64, tiny sizes)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from gpucav.coating.options import (CoatingConfig, Coupling, Geometry, LoadConfig, LoadSource,
                                    MaterialConfig, MaterialModel, Preset, Spatial, Temporal)
from gpucav.config import Case, OutputConfig, TimeConfig
from gpucav.schema import ConfigError


def _case(coating, t_end=2e-7, samples=5):
    return Case(name="t", time=TimeConfig(t_end=t_end), output=OutputConfig(samples=samples, checkpoints=0),
                coating=coating)


def _small(**kw):
    base = dict(geometry=Geometry.AXISYMMETRIC, thickness=40e-6, width=80e-6, cells_across=6,
                material=MaterialConfig(model=MaterialModel.JOHNSON_COOK, preset=Preset.POLYUREA),
                load=LoadConfig(amplitude=100e6, radius=30e-6, temporal=Temporal.HALF_SINE, duration=0.2e-6))
    base.update(kw)
    return CoatingConfig(**base)


def test_validation_messages_name_the_field():
    assert _case(_small()).validate() == []
    bad_case = _case(CoatingConfig(geometry=Geometry.THREE_D, thickness=-1.0, cfl=2.0,
                                   load=LoadConfig(source=LoadSource.FLUID)))
    msgs = bad_case.validate()
    assert any(m.startswith("coating.thickness:") for m in msgs)
    assert any(m.startswith("coating.cfl:") for m in msgs)
    from gpucav.coating.options import check_case

    assert any(m.startswith("coating.load.source:") for m in check_case(bad_case))  # needs a fluid section
    # with C = 1.61 the bracket 1 + C ln(r) is negative below r = exp(-1/C) ~ 0.537
    bad = _small(material=MaterialConfig(preset=Preset.POLYUREA, rate_ratio_min=0.5))
    msgs = _case(bad).validate()
    assert any("coating.material.rate_ratio_min" in m and "0.537" in m for m in msgs)
    custom = _small(material=MaterialConfig(preset=Preset.CUSTOM))
    assert any("coating.material.preset" in m for m in _case(custom).validate())
    with pytest.raises(ConfigError, match="did you mean 'thickness'"):
        Case.from_dict({"coating": {"thicknes": 1e-4}})
    c = _case(_small())
    assert Case.from_dict(c.to_dict()) == c


def test_johnson_cook_rate_clamp_and_table1():
    from gpucav.coating.materials import johnson_cook_flow_stress, resolve

    m = resolve(MaterialConfig(preset=Preset.POLYUREA))
    # Table 1 values (Chahine et al. 2016)
    assert (m.jc_a, m.jc_b, m.jc_n, m.jc_c, m.jc_m, m.t_ref, m.t_melt, m.shear_modulus) == (
        4.343e5, 1.447e5, 0.613, 1.61, 1.5, 298.0, 750.0, 4.13e7)
    vs = resolve(MaterialConfig(preset=Preset.VS))
    assert math.isclose(vs.jc_a, m.jc_a / 10) and math.isclose(vs.shear_modulus, m.shear_modulus / 10)
    assert vs.bulk_modulus == m.bulk_modulus and vs.density == m.density
    # below the reference rate the bracket is clamped at 1 (never negative)
    low = johnson_cook_flow_stress(m, 0.0, np.array([0.0, 1e-3, 0.5, 1.0]), m.t_ref)
    assert np.allclose(low, m.jc_a)
    hi = johnson_cook_flow_stress(m, 0.1, 1e4, m.t_ref)
    assert math.isclose(hi, (m.jc_a + m.jc_b * 0.1 ** m.jc_n) * (1 + m.jc_c * math.log(1e4)))
    assert johnson_cook_flow_stress(m, 0.1, 1e4, m.t_melt) == 0.0


def test_adapter_restart_reproduces(cpu_device):
    from gpucav.simulation import build_simulation

    case = _case(_small(), t_end=2e-7, samples=3)
    a = build_simulation(case, cpu_device)
    a.advance(1e-7)
    saved = a.state_dict()
    a.advance()
    b = build_simulation(case, cpu_device)
    b.load_state_dict(saved)
    b.advance()
    sa, sb = a.modules[0].state_dict(), b.modules[0].state_dict()
    for k in ("x", "v", "ep", "tau", "be"):
        assert np.array_equal(sa[k], sb[k]), k
    assert a.series["pit_depth"] == b.series["pit_depth"]
    assert a.series["pit_depth"][-1] > 0  # the load dents the surface
    assert a.modules[0].mpm.substeps > 10  # sub-cycled at its own CFL inside one loop step


def test_wall_load_matches_synthetic_and_returns_velocity(cpu_device):
    """A uniform WallLoad of 1 MPa (coords on a stretched grid) must act exactly like the
    synthetic uniform load of the same size; surface_velocity comes back on the coords."""
    from gpucav.coating.adapter import make_module
    from gpucav.contracts import WallLoad

    def cfg(source, coupling=Coupling.ONE_WAY):
        return _small(material=MaterialConfig(model=MaterialModel.ELASTIC, preset=Preset.POLYUREA),
                      load=LoadConfig(source=source, coupling=coupling, amplitude=1e6, radius=1.0,
                                      spatial=Spatial.UNIFORM, temporal=Temporal.STEP))
    case = _case(cfg(LoadSource.SYNTHETIC))
    syn = make_module(case, cpu_device)
    coupled = make_module(_case(cfg(LoadSource.FLUID, Coupling.TWO_WAY)), cpu_device)
    r = np.geomspace(1e-7, 2e-4, 37)
    load = WallLoad(coords=(r,), pressure=np.full(37, 1e6 + 101325.0), geometry="axisymmetric")
    load.pressure -= 101325.0
    for k in range(4):
        coupled.apply_wall_pressure(load)
        coupled.step(k * 2e-8, 2e-8)
        syn.step(k * 2e-8, 2e-8)
    assert np.allclose(coupled.mpm.x.to_numpy(), syn.mpm.x.to_numpy(), rtol=0, atol=1e-15)
    vel = coupled.surface_velocity()
    assert vel.shape == r.shape and np.all(np.isfinite(vel)) and vel[0] < 0  # moving into the layer
    assert syn.surface_velocity() is None  # one-way: the fluid keeps a rigid wall


def test_failure_removes_material(cpu_device):
    from gpucav.coating.adapter import make_module

    cfg = _small(material=MaterialConfig(model=MaterialModel.JOHNSON_COOK, preset=Preset.POLYUREA,
                                         failure_plastic_strain=0.3))
    mod = make_module(_case(cfg), cpu_device)
    for k in range(10):
        mod.step(k * 2e-8, 2e-8)
    failed = (mod.mpm.state.to_numpy() & 8) != 0
    assert failed.any()  # measured: 48 particles detached
    mass, vol = mod.mpm.removed()
    assert mass > 0
    # mass accounting: live + removed is the initial mass of the layer, rho * pi W^2 H (axisymmetric
    # disc of radius W = 80 um, thickness H = 40 um), to round-off (measured 2e-16)
    live_mass = 2 * math.pi * mod.mpm.mass_np[~failed].sum()
    m0 = mod.mpm.mat.density * math.pi * 80e-6 ** 2 * 40e-6
    assert live_mass + mass == pytest.approx(m0, rel=1e-12)
    s = mod.sample(2e-7)
    assert s["removed_mass"] == mass
    # the failure test runs in the stress kernel right after the plastic increment of the same substep,
    # so no live particle carries eps_p >= 0.3 (no one-step overshoot on the live side; measured max
    # 0.291, while the failed ones overshoot to <= 0.306)
    assert s["max_plastic_strain"] < 0.3


def test_outputs_vtk_and_plots(cpu_device, tmp_path):
    from gpucav.coating.adapter import make_module

    mod = make_module(_case(_small()), cpu_device)
    mod.step(0.0, 1e-7)
    ds = mod.vtk_datasets(1e-7)["coating"]
    assert ds.n_points == mod.mpm.n
    for name in ("plastic_strain", "von_mises", "pressure", "displacement", "failed"):
        assert name in ds.point_data
    series = {"t": np.linspace(0, 1e-7, 5), "pit_depth": np.linspace(0, 1e-6, 5), "p_centre": np.ones(5)}
    paths = mod.plots(tmp_path, series)
    assert len(paths) == 3 and all(p.stat().st_size > 1000 for p in paths)
    summ = mod.summary(series)
    assert summ["max_pit_depth"] == (1e-6, "m")


@pytest.mark.parametrize("name", ["fig29_polyurea_500MPa", "fig30_polyurea_100MPa", "fig34_vs_coating_pit",
                                  "fig28_al7075_plate", "coating_p_wave", "taylor_bar_copper"])
def test_case_smoke(name, cpu_device, tmp_path):
    from gpucav.cases import load_module
    from gpucav.runner import run_case

    mod = load_module(name)
    assert mod.DESCRIPTION
    case = mod.make_case(**{"coating.cells_across": 4, "time.t_end": 5e-8, "output.samples": 3,
                            "output.vtk_frames": 1, "output.plots": False}).checked()
    res = run_case(case, tmp_path, cpu_device, progress=False)
    assert np.isfinite(res.summary["final_pit_depth"]["value"])
    assert (tmp_path / "coating.pvd").exists()


def test_planar_wall_load_spanning_both_sides_is_symmetrised(cpu_device):
    """A planar fluid wall from -x to +x: the half-model layer gets (p(x) + p(-x)) / 2."""
    from gpucav.coating.adapter import make_module
    from gpucav.contracts import WallLoad

    cfg = _small(geometry=Geometry.PLANAR, load=LoadConfig(source=LoadSource.FLUID))
    mod = make_module(_case(cfg), cpu_device)
    x = np.linspace(-1e-4, 1e-4, 41)
    mod.apply_wall_pressure(WallLoad(coords=(x,), pressure=1e6 * (1.0 + x / 1e-4), geometry="planar"))
    table = mod.mpm.ptab.to_numpy()
    assert np.allclose(table, 1e6) and mod.mpm.pscale == 1.0  # the odd part cancels exactly
