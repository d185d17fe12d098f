"""BemConfig validation: every bad input is reported with its field name, nothing asserts."""
from __future__ import annotations

import pytest

from gpucav.bem.adapter import make_module
from gpucav.bem.module import BemModule
from gpucav.bem.module3d import Bem3DModule
from gpucav.bem.options import BemConfig, BemGeometry, ShearFlowConfig, check_case
from gpucav.config import Case, ConfigError


def _problems(**kw):
    return Case(bem=BemConfig(**kw)).validate()


def test_default_is_valid():
    assert _problems() == []


@pytest.mark.parametrize("kw,field", [
    ({"R0": -1e-6}, "bem.R0"),
    ({"standoff": 5e-6}, "bem.standoff"),
    ({"node_count": 4}, "bem.node_count"),
    ({"quad_points": 1}, "bem.quad_points"),
    ({"polytropic_k": 2.0}, "bem.polytropic_k"),
    ({"equilibrium_pressure": None, "p_gas0": None}, "bem.p_gas0"),
    ({"equilibrium_pressure": None, "p_gas0": -5.0}, "bem.p_gas0"),
    ({"handoff_fraction": 0.0}, "bem.handoff_fraction"),
    ({"phi_step": 2.0}, "bem.phi_step"),
    ({"wall_probe_radii": (-1e-6,)}, "bem.wall_probe_radii"),
    ({"standoff": None}, "bem.wall_probe_radii"),  # probes need a wall
    ({"shear": ShearFlowConfig(edge_velocity=10.0)}, "bem.shear.edge_velocity"),  # shear needs 3D
    ({"shear": ShearFlowConfig(edge_velocity=-1.0, thickness=0.0)}, "bem.shear.thickness"),
    ({"handoff_to_fluid": True, "stop_at_handoff": False}, "bem.handoff_to_fluid"),
    ({"handoff_to_fluid": True, "geometry": BemGeometry.THREE_D}, "bem.handoff_to_fluid"),
])
def test_bad_inputs_are_named(kw, field):
    probs = _problems(**kw)
    assert probs, f"{kw} was accepted"
    assert any(p.startswith(field) for p in probs), probs


def test_all_problems_at_once():
    probs = _problems(R0=-1.0, node_count=2, quad_points=99)
    assert {p.split(":")[0] for p in probs} >= {"bem.R0", "bem.node_count", "bem.quad_points"}


def test_from_dict_rejects_unknown_key_with_hint():
    with pytest.raises(ConfigError) as e:
        Case.from_dict({"bem": {"node_cout": 33}})
    assert "did you mean 'node_count'" in str(e.value)


def test_enum_and_none_round_trip():
    case = Case.from_dict({"bem": {"geometry": "axisymmetric", "standoff": None, "wall_probe_radii": []}})
    assert case.bem.geometry is BemGeometry.AXISYMMETRIC and case.bem.standoff is None
    assert Case.from_dict(case.to_dict()) == case


def test_cross_checks():
    # equilibrium below the vapour pressure would need a negative gas pressure
    case = Case(bem=BemConfig(equilibrium_pressure=1000.0, R0=1e-3))
    assert any(p.startswith("bem.equilibrium_pressure") for p in check_case(case))
    assert check_case(Case(bem=BemConfig())) == []
    # the compressible hand-off needs the compressible solver
    assert any(p.startswith("bem.handoff_to_fluid") for p in check_case(Case(bem=BemConfig(handoff_to_fluid=True))))


def test_three_d_geometry_validates_and_builds_the_panel_module():
    """'3d' is a valid geometry (the triangular-panel solver is part of the package): no bem.geometry
    problem, and make_module builds the 3D adapter for it, the axisymmetric one by default."""
    assert not any(p.startswith("bem.geometry") for p in _problems(geometry=BemGeometry.THREE_D))
    m3 = make_module(Case(bem=BemConfig(geometry=BemGeometry.THREE_D, mesh_frequency=2)).checked())
    assert isinstance(m3, Bem3DModule) and len(m3.solver.nodes) == 10 * 2 ** 2 + 2
    assert isinstance(make_module(Case(bem=BemConfig()).checked()), BemModule)