"""Simulation adapter of the 3D BEM (gpucav.bem.module3d, built by gpucav.bem.adapter.make_module): contract smoke test."""
from __future__ import annotations

import dataclasses
import importlib.util
import pathlib
import types

import numpy as np
import pytest

from gpucav.bem.adapter import make_module
from gpucav.bem.module3d import STOP_CODES

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _case(name: str, **overrides):
    spec = importlib.util.spec_from_file_location(name, ROOT / "cases" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.make_case(**overrides)


def _small(case, frequency: int = 2):
    """The case with a coarse 3D mesh (BemConfig has no mesh_frequency field yet)."""
    bem = {f.name: getattr(case.bem, f.name) for f in dataclasses.fields(case.bem)}
    bem["mesh_frequency"] = frequency
    return types.SimpleNamespace(bem=types.SimpleNamespace(**bem), liquid=case.liquid, driving=case.driving)


@pytest.mark.parametrize("name", ["fig15_shear_thick", "fig16_shear_thin"])
def test_shear_cases_validate_and_step(name):
    """The shear cases validate as 3D cases; the adapter steps them, the bubble
    grows (p_gas0 > p_inf) and drifts downstream (+x) with the basic flow."""
    case = _case(name)
    assert case.validate() == []
    mod = make_module(_small(case))
    t = 0.0
    R_start = mod.sample(t)["R_eq"]
    for _ in range(4):
        dt = mod.max_dt(t)
        mod.step(t, dt)
        t += dt
    s = mod.sample(t)
    assert set(mod.units) >= set(s)
    assert s["R_eq"] > R_start  # it grows (the coarse polyhedron's own volume deficit cancels out)
    assert s["centroid_x"] > 1e-3 * case.bem.R0  # carried downstream by a measurable amount
    assert s["bem_stop"] == STOP_CODES["running"]


def test_module_restart_roundtrip():
    """state_dict / load_state_dict continue exactly (1e-12 relative on R_eq)."""
    small = _small(_case("fig15_shear_thick"))
    a = make_module(small)
    t = 0.0
    for _ in range(3):
        dt = a.max_dt(t)
        a.step(t, dt)
        t += dt
    st = {k: np.copy(v) for k, v in a.state_dict().items()}
    b = make_module(small)
    b.load_state_dict(st)
    for m in (a, b):
        tt = t
        for _ in range(2):
            dt = m.max_dt(tt)
            m.step(tt, dt)
            tt += dt
    assert b.sample(0)["R_eq"] == pytest.approx(a.sample(0)["R_eq"], rel=1e-12)
    assert "bem_R_max" in b.summary({})
