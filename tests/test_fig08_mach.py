"""fig08_submerged_jet's ``sound_speed`` parameter: a slower Tillotson liquid (same density and viscosity) that lifts
the jet Mach number from 0.067 to ~0.2 and cuts the acoustic-CFL step count ~2.6x (docs in the case file;
r-z comparison against real water in the session notes mach-scale.md).  Checks on the EOS only (no run): cheap."""
import math

import pytest

from gpucav.cases import load_module
from gpucav.cli import main
from gpucav.fluid.jetstats import _liquid_sound_speed
from gpucav.fluid.options import MaterialConfig
from gpucav.materials import TILLOTSON_WATER, density_from_pressure

JET = load_module("fig08_submerged_jet")


@pytest.mark.parametrize("c", [300.0, 500.0, 750.0, 2000.0])
@pytest.mark.parametrize("ambient", [1.0e5, 3.0e6])
def test_sound_speed_is_the_requested_one(c, ambient):
    """The liquid's sound speed from its EOS at the case's ambient state equals the request, its density at P_amb
    is 1000 kg/m^3 and its viscosity is water's, to round-off (1e-12: brentq's xtol is 1e-14 rho0; the rest is
    a few float64 operations); the cold curve keeps water's shape (B/A, C/A)."""
    case = JET.make_case(sound_speed=c, ambient=ambient)
    mc = case.fluid.materials[0]
    m = mc.resolve()
    rho = density_from_pressure(m, ambient)
    assert rho == pytest.approx(1000.0, rel=1e-12)
    assert math.sqrt(float(m.sound_speed_squared_rp(rho, ambient))) == pytest.approx(c, rel=1e-12)
    assert mc.viscosity == JET.MU and case.liquid.density == JET.RHO and case.liquid.sound_speed == c
    w = TILLOTSON_WATER
    assert mc.B / mc.A == pytest.approx(w["B"] / w["A"], rel=1e-12)
    assert mc.C / mc.A == pytest.approx(w["C"] / w["A"], rel=1e-12)
    assert (mc.omega, mc.e0) == (w["omega"], w["e0"])
    assert JET.jet_numbers(ambient, c)["Mach"] == pytest.approx(JET.V0 / c, rel=1e-12)
    # the summary's jet_mach (gpucav/fluid/jetstats.py) reads the same sound speed
    assert _liquid_sound_speed(case, case.driving.p0) == pytest.approx(c, rel=1e-12)
    assert case.checked() is not None


def test_default_is_real_water():
    """Without the parameter the liquid is the paper's Tillotson water (c = 1483 m/s at 0.1 MPa, Mach 0.067)."""
    case = JET.make_case()
    assert case.fluid.materials[0] == MaterialConfig(name="water", viscosity=JET.MU)
    n = JET.jet_numbers(1.0e5)
    assert n["c"] == pytest.approx(1483.25, abs=0.01) and n["Mach"] == pytest.approx(0.0674, abs=1e-4)


@pytest.mark.parametrize("bad", ["0", "-500", "299", "nan", "inf", "fast"])
def test_bad_sound_speed_is_refused(bad, tmp_path, capsys):
    """A non-positive, too slow (c < 3 V0: jet Mach > 1/3), non-finite or non-numeric value: exit 2 before any
    step, with the field named."""
    code = main(["run", "fig08_submerged_jet", "--device", "cpu", "--no-progress", "--out", str(tmp_path / "r"),
                 "--param", f"sound_speed={bad}"])
    assert code == 2
    assert "sound_speed" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
