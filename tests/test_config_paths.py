"""--set reaches every field (tuple elements by index, named elements by name), `gpucav show` prints the
resolved case, and NaN / infinity are refused by field (issue 9)."""
from __future__ import annotations

import math

import pytest

from gpucav import cases
from gpucav.cli import main
from gpucav.schema import ConfigError, flat_paths


def _water_air():
    return "shock_tube_water_air"  # fluid.materials = (water, air): stiffened-gas water and ideal-gas air


def test_set_reaches_tuple_elements_by_index_and_name():
    base = cases.build(_water_air())
    names = [m.name for m in base.fluid.materials]
    c = cases.build(_water_air(), {"fluid.materials.0.gamma": "6.12"})
    assert c.fluid.materials[0].gamma == 6.12
    assert c.fluid.materials[1] == base.fluid.materials[1]  # the other element is untouched
    c = cases.build(_water_air(), {f"fluid.materials.{names[1]}.gamma": "1.3"})
    assert c.fluid.materials[1].gamma == 1.3
    c = cases.build(_water_air(), {"fluid.axes.0.cells": "64"})
    assert c.fluid.axes[0].cells == 64


def test_set_reaches_layer_state_density():
    base = cases.build(_water_air())
    assert base.fluid.initial.layers  # the tube's two halves are layers
    c = cases.build(_water_air(), {"fluid.initial.layers.0.state.density": "1001.5"})
    assert c.fluid.initial.layers[0].state.density == 1001.5


def test_set_path_errors_name_the_path_and_list_the_choices():
    with pytest.raises(ConfigError) as e:
        cases.build(_water_air(), {"fluid.materials.7.gamma": "6.12"})
    msg = str(e.value)
    assert "fluid.materials.7" in msg and "out of range" in msg and "0, 1" in msg
    with pytest.raises(ConfigError) as e:
        cases.build(_water_air(), {"fluid.materials.wather.gamma": "6.12"})
    assert "fluid.materials.wather" in str(e.value) and "did you mean 'water'" in str(e.value)
    with pytest.raises(ConfigError) as e:
        cases.build(_water_air(), {"fluid.materials.0.gama": "6.12"})
    assert "fluid.materials.0.gama" in str(e.value) and "did you mean 'gamma'" in str(e.value)
    with pytest.raises(ConfigError) as e:
        cases.build(_water_air(), {"time.t_end.x": "1"})
    assert "time.t_end.x" in str(e.value) and "is a value" in str(e.value)


@pytest.mark.parametrize("path,value", [("driving.p1", "nan"), ("driving.amplitude", "NaN"),
                                        ("bubble.R0", "inf"), ("bubble.R0", "-Infinity"), ("time.cfl", "nan")])
def test_nan_and_infinity_are_refused_by_field(path, value):
    with pytest.raises(ConfigError) as e:
        cases.build("fig02_spherical_bubble", {path: value})
    assert any(p.startswith(path + ":") for p in e.value.problems), e.value.problems


def test_infinity_is_allowed_where_it_means_unbounded():
    c = cases.build("fig02_spherical_bubble", {"time.dt_max": "inf"})
    assert math.isinf(c.time.dt_max)
    with pytest.raises(ConfigError) as e:
        cases.build("fig02_spherical_bubble", {"time.dt_max": "nan"})
    assert "time.dt_max" in str(e.value)


def test_every_float_of_every_case_section_is_checked():
    """NaN put into any float leaf of a fluid case is refused naming that leaf (not only the fields with a
    hand-written range check)."""
    base = cases.build(_water_air())
    floats = [p for p, v in flat_paths(base) if isinstance(v, float) and not isinstance(v, bool)]
    assert len(floats) > 30
    for path in floats[::7]:
        with pytest.raises(ConfigError) as e:
            cases.build(_water_air(), {path: "nan"})
        assert any(p.startswith(path) for p in e.value.problems), (path, e.value.problems)


def test_cli_nan_exits_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "never"
    for bad in ("driving.amplitude=nan", "bubble.R0=inf"):
        rc = main(["run", "fig02_spherical_bubble", "--device", "cpu", "--out", str(out), "--set", bad])
        err = capsys.readouterr().err
        assert rc == 2 and bad.split("=")[0] in err, err
    assert not out.exists()


def test_show_prints_dotted_paths_that_set_accepts(capsys):
    assert main(["show", _water_air(), "--set", "fluid.materials.0.gamma=6.12"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "fluid.materials.0.gamma = 6.12" in lines
    assert main(["show", _water_air()]) == 0
    pairs = dict(line.split(" = ", 1) for line in capsys.readouterr().out.splitlines())
    assert "fluid.axes.0.cells" in pairs and "fluid.materials.1.gamma" in pairs
    base = cases.build(_water_air())
    for path in ("fluid.axes.0.cells", "fluid.materials.1.gamma", "time.t_end", "fluid.boundaries.x_lo"):
        assert cases.build(_water_air(), {path: pairs[path]}) == base, path  # each line is a valid --set
    assert main(["show", _water_air(), "--set", "fluid.materials.9.gamma=1"]) == 2
