"""Case: from_dict / to_dict round trip, unknown keys, type errors, every problem at once."""
from __future__ import annotations

import pytest

from gpucav.cases import apply_overrides, build
from gpucav.config import BubbleModel, Case, SphericalBubbleConfig
from gpucav.schema import ConfigError


def test_round_trip_of_every_case():
    from gpucav.cases import available, load_module

    for name, path in available().items():
        case = load_module(str(path)).make_case()
        assert Case.from_dict(case.to_dict()) == case, name
        assert case.validate() == [], name  # every shipped case is valid as it stands


def test_unknown_key_has_hint():
    with pytest.raises(ConfigError) as e:
        Case.from_dict({"bubble": {"R00": 1e-6}})
    msg = str(e.value)
    assert "bubble.R00" in msg and "did you mean 'R0'" in msg


def test_wrong_type_and_bad_enum_name_the_field():
    with pytest.raises(ConfigError) as e:
        Case.from_dict({"time": {"t_end": "soon"}, "bubble": {"model": "rayleigh"}})
    msg = str(e.value)
    assert "time.t_end: expected a number" in msg
    assert "bubble.model" in msg and "rayleigh_plesset" in msg
    assert len(e.value.problems) == 2  # both reported at once


def test_validate_returns_every_problem():
    case = Case(bubble=SphericalBubbleConfig(R0=-1.0, polytropic_k=3.0)).replace(
        time=Case().time.__class__(t_end=-1.0))
    problems = case.validate()
    joined = "\n".join(problems)
    assert "bubble.R0" in joined and "bubble.polytropic_k" in joined and "time.t_end" in joined


def test_overrides_are_type_checked():
    case = build("fig02_spherical_bubble", {"bubble.R0": "5e-6", "bubble.model": "keller_herring"})
    assert case.bubble.R0 == 5e-6 and case.bubble.model == BubbleModel.KELLER_HERRING
    with pytest.raises(ConfigError, match="bubble.R0: expected a number"):
        apply_overrides(case, {"bubble.R0": "big"})
    with pytest.raises(ConfigError, match="did you mean 'polytropic_k'"):
        apply_overrides(case, {"bubble.polytropic": "1.2"})


def test_cfl_is_bounded_by_the_dimension():
    # The unsplit update adds the axes' Courant numbers: dim x cfl <= 1 is checked, naming time.cfl.  3D at
    # 0.4 (sum 1.2, the odd-even blow-up seen in nuclei_single_bubble) is refused; 0.3 (0.9) is fine; 2D at
    # 0.5 (sum 1.0) passes and 0.6 does not; a case without a fluid grid keeps the field's own range.
    c3 = build("rayleigh_collapse_compressible_3d", {}, {})
    assert c3.time.cfl == 0.3 and c3.validate() == []
    bad = apply_overrides(c3, {"time.cfl": "0.4"}).validate()
    assert len(bad) == 1 and bad[0].startswith("time.cfl: 0.4") and "3 x cfl" in bad[0]
    c2 = build("rayleigh_collapse_compressible", {}, {})
    assert apply_overrides(c2, {"time.cfl": "0.5"}).validate() == []
    assert apply_overrides(c2, {"time.cfl": "0.6"}).validate()[0].startswith("time.cfl: 0.6")
    assert apply_overrides(build("rayleigh_collapse", {}, {}), {"time.cfl": "0.9"}).validate() == []
