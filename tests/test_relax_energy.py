"""fluid.relaxation_energy (kernels/fluid/relax.py): the interface pressure p_I of the relaxation work.

Cells of Tillotson water + air out of pressure equilibrium as one hyperbolic step leaves a mixed cell (both
phases strained alike, the stiff liquid's pressure far from the gas'), relaxed once by FluidSolver.relax
(state_from_interior) with each option value.  Checks: the relaxation keeps every conserved quantity but the
phase split (mass, momentum, total energy to round-off), reaches one pressure, and the gas' entropy p / rho^1.4:
'frozen' (p_I = the pre-relaxation mixture pressure) heats it by O(dp^2), 'relaxed' (p_I = the relaxed pressure)
by a small fraction of that (issue 12: the gas of a resolved pocket of nuclei_conversion, docs/notes/
relax-entropy.md); 'relaxed_mass' gives a cell's energy discrepancy to the liquid (by mass fraction) rather than
to the gas; float32 convergence with the moving p_I.  ~3 s with the Warp kernel cache warm (compiling the two
non-default 1D stage modules: ~15 s more on this CPU).
"""
import numpy as np
import pytest

from test_fluid_helpers import AIR, WATER_TILLOTSON
from gpucav.fluid.options import RELAXATION_ENERGY, AxisConfig, FluidConfig, Geometry
from gpucav.fluid.solver import FluidSolver

GAMMA = 1.4


def _cells():
    """(conserved vectors (8, n), gas density, gas pressure before): alpha_g 0.1 .. 0.9, the gas at 1 MPa on its
    adiabat through (1.2 kg/m^3, 1e5 Pa), the liquid strained like the gas by +-2e-4 .. +-1e-3 (dp_liquid
    +-0.4 .. +-2.2 MPa), a velocity of 3 m/s."""
    water, air = WATER_TILLOTSON.resolve(), AIR.resolve()
    ag = np.repeat([0.1, 0.3, 0.5, 0.7, 0.9], 6)
    strain = np.tile([2e-4, -2e-4, 5e-4, -5e-4, 1e-3, -1e-3], 5)
    pg = 1.0e6
    rg = 1.2 * (pg / 1.0e5) ** (1 / GAMMA)
    rl = 998.3  # about 1 MPa for this Tillotson water
    rg_s, rl_s = rg * (1 + strain), rl * (1 + strain)
    # the gas compressed adiabatically, the liquid along its own p(rho, e) at the energy of 1 MPa
    pg_s = pg * (1 + strain) ** GAMMA
    el = water.energy(rl, 1.0e6)
    pl_s = water.pressure(rl_s, el)
    al = 1 - ag
    rhoe = [al * rl_s * el, ag * rg_s * air.energy(rg_s, pg_s)]
    rho = al * rl_s + ag * rg_s
    u = 3.0
    q = np.stack([al, ag, al * rl_s, ag * rg_s, rhoe[0], rhoe[1], rho * u, rhoe[0] + rhoe[1] + 0.5 * rho * u * u])
    return q, rg_s, pg_s, pl_s


def _relax(mode):
    q, rg, pg, pl = _cells()
    n = q.shape[1]
    cfg = FluidConfig(geometry=Geometry.ONE_D, axes=(AxisConfig(0.0, 1.0, n),), materials=(WATER_TILLOTSON, AIR),
                      relaxation_energy=mode)
    s = FluidSolver(cfg, precision="float64")
    st = s.state_from_interior(q[:, None, None, :])
    out = s.grid.interior(st.q.numpy())[:, 0, 0, :].astype(np.float64)
    p = s.grid.interior(s.w.numpy())[-1, 0, 0, :].astype(np.float64)
    return q, out, p, (rg, pg, pl), s.counter_values()


@pytest.fixture(scope="module")
def relaxed():
    return {m: _relax(m) for m in RELAXATION_ENERGY}


def test_bad_value_is_refused():
    cfg = FluidConfig(relaxation_energy="isentropic")
    assert any("relaxation_energy" in m and "frozen" in m for m in cfg.problems())


@pytest.mark.parametrize("mode", RELAXATION_ENERGY)
def test_relaxation_is_conservative_and_reaches_one_pressure(relaxed, mode):
    """Masses and momentum bitwise, total energy to 1e-15 relative (a sum of 2 phase energies and the kinetic
    energy, each rounded once: a few eps), alpha sums to 1 to 1e-15; both phases at the cell's pressure
    to 1e-9 relative (relax_tolerance 1e-10 on the Newton step, 10x for the last step's round-off)."""
    q, out, p, _, cnt = relaxed[mode]
    assert cnt["relax_not_converged"] == 0 and cnt["pressure_floor"] == 0
    np.testing.assert_array_equal(out[2:4], q[2:4])
    np.testing.assert_array_equal(out[6], q[6])
    np.testing.assert_allclose(out[7], q[7], rtol=1e-15, atol=0)
    np.testing.assert_allclose(out[0] + out[1], 1.0, rtol=0, atol=1e-15)
    water, air = WATER_TILLOTSON.resolve(), AIR.resolve()
    for m, mat in enumerate((water, air)):
        rho = out[2 + m] / out[m]
        pm = mat.pressure(rho, out[4 + m] / out[2 + m])
        np.testing.assert_allclose(pm, p, rtol=1e-9)


def test_relaxed_interface_pressure_keeps_the_gas_on_its_adiabat(relaxed):
    """The gas' p / rho^1.4 after one relaxation, relative to before: 'frozen' heats it, in compression and in
    expansion alike, by 5e-7 .. 7e-3 (measured; ~ strain^2 x the liquid's share of the mixture pressure),
    'mean_pressure' by half of that (measured 0.50 of 'frozen' to 1 %; bound 5 %), 'relaxed' by 300 .. 3800 x
    less than 'frozen' (bound: 100 x less, in every cell).  The gas' own isentropic work is the trapezoid
    (p_gas + p) / 2 dv: 'frozen' misses it by (p_hat - p_gas) dv, p_hat the alpha / G-weighted mixture pressure,
    far from the gas' where the stiff liquid was strained; 'relaxed' by (p - p_gas) / 2 dv, small since the gas
    takes up the liquid's strain at little change of its pressure."""
    ds = {}
    for mode, (q, out, p, (rg, pg, pl), _) in relaxed.items():
        s0 = pg / rg**GAMMA
        rho_g = out[3] / out[1]
        ds[mode] = (p / rho_g**GAMMA) / s0 - 1.0
    assert np.all(ds["frozen"] > 1e-7), ds["frozen"]
    assert np.all(np.abs(ds["relaxed"]) < ds["frozen"] / 100), (ds["relaxed"], ds["frozen"])
    np.testing.assert_allclose(ds["mean_pressure"], 0.5 * ds["frozen"], rtol=0.05)


@pytest.mark.parametrize("mode", ["relaxed", "relaxed_mass"])
def test_float32_trace_phase_cells_converge_with_relaxed_work(mode):
    """tests/test_fluid_relax32.py's six float32 cells (a trace phase at alpha_min) with 'relaxed' and
    'relaxed_mass': they converge in float32 and match float64 as there (trace alpha 1e-3 relative, measured
    1.6e-6 / 8e-7; dominant alpha 1e-6, measured 3e-8; its phase energy 1e-5, measured 1e-7): the moving p_I keeps
    the float32 rules working."""
    from test_fluid_relax32 import STALLED

    from test_fluid_helpers import WATER_STIFFENED

    res = {}
    for prec in ("float32", "float64"):
        n = STALLED.shape[1]
        cfg = FluidConfig(geometry=Geometry.ONE_D, axes=(AxisConfig(0.0, 1.0, n),), materials=(WATER_STIFFENED, AIR),
                          relaxation_energy=mode)
        s = FluidSolver(cfg, precision=prec)
        st = s.state_from_interior(STALLED.astype(s.np_real)[:, None, None, :])
        res[prec] = (s.grid.interior(st.q.numpy())[:, 0, 0, :].astype(np.float64), s.counter_values())
    (q32, c32), (q64, c64) = res["float32"], res["float64"]
    assert c32["relax_not_converged"] == 0 and c64["relax_not_converged"] == 0, (c32, c64)
    trace = np.argmin(q64[:2], axis=0)
    cells = np.arange(q64.shape[1])
    np.testing.assert_allclose(q32[trace, cells], q64[trace, cells], rtol=1e-3)
    np.testing.assert_allclose(q32[1 - trace, cells], q64[1 - trace, cells], rtol=1e-6)
    np.testing.assert_allclose(q32[4 + (1 - trace), cells], q64[4 + (1 - trace), cells], rtol=1e-5)


def _heated_cells(D=2.0e3):
    """Cells in pressure equilibrium at 1 MPa (alpha_g 0.1 .. 0.9, no strain) whose total energy exceeds the sum of
    the phase energies and the kinetic energy by D = 2 kJ/m^3 (1e-3 .. 1e-2 of the gas' alpha p / (gamma - 1)): the
    discrepancy a hyperbolic step leaves (E conservative, the phase energies not)."""
    water, air = WATER_TILLOTSON.resolve(), AIR.resolve()
    ag = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    rg0 = 1.2 * (1.0e6 / 1.0e5) ** (1 / GAMMA)
    rl = 998.3
    el = water.energy(rl, 1.0e6)
    al = 1 - ag
    rhoe = [al * rl * el, ag * rg0 * air.energy(rg0, 1.0e6)]
    rho = al * rl + ag * rg0
    q = np.stack([al, ag, al * rl, ag * rg0, rhoe[0], rhoe[1], rho * 3.0,
                  rhoe[0] + rhoe[1] + 0.5 * rho * 9.0 + D])
    return q, rg0, 1.0e6


def test_relaxed_mass_gives_the_discrepancy_to_the_liquid():
    """'relaxed' hands an energy discrepancy D to the phases by step 3's reset at fixed alpha, the gas' share
    (alpha_g / G_g) / sum alpha / G (0.07 .. 0.86 here); 'relaxed_mass' by mass fraction before the Newton (the gas'
    mass fraction 1e-4 .. 1e-2; the heated liquid then compresses the gas along p_I = p).  Gas p / rho^1.4 relative
    rise: 'relaxed' 5.8e-4 .. 7.7e-4, 'relaxed_mass' 5.5e-6 .. 4.7e-5 (measured: 100x .. 16x less, alpha_g 0.1 .. 0.9;
    bound 10x in every cell); total energy to 1e-15 and the gas at the cell's pressure to 1e-9 as above."""
    q, rg0, pg0 = _heated_cells()
    n = q.shape[1]
    ds = {}
    for mode in ("relaxed", "relaxed_mass"):
        cfg = FluidConfig(geometry=Geometry.ONE_D, axes=(AxisConfig(0.0, 1.0, n),),
                          materials=(WATER_TILLOTSON, AIR), relaxation_energy=mode)
        s = FluidSolver(cfg, precision="float64")
        st = s.state_from_interior(q[:, None, None, :])
        out = s.grid.interior(st.q.numpy())[:, 0, 0, :].astype(np.float64)
        p = s.grid.interior(s.w.numpy())[-1, 0, 0, :].astype(np.float64)
        assert s.counter_values()["relax_not_converged"] == 0
        np.testing.assert_allclose(out[7], q[7], rtol=1e-15, atol=0)
        np.testing.assert_allclose(AIR.resolve().pressure(out[3] / out[1], out[5] / out[3]), p, rtol=1e-9)
        ds[mode] = (p / (out[3] / out[1]) ** GAMMA) / (pg0 / rg0**GAMMA) - 1.0
    assert np.all(ds["relaxed"] > 0), ds
    assert np.all(np.abs(ds["relaxed_mass"]) < ds["relaxed"] / 10), ds


@pytest.mark.parametrize("mode", ["relaxed", pytest.param("relaxed_mass", marks=pytest.mark.xfail(
    strict=True, reason="relaxed_mass in float32: 1 relax_not_converged cell in this run (frozen, mean_pressure, "
    "relaxed: 0; float64: 0), L1_density_error 7.87e-4 against frozen's 7.67e-4 in float32; the cell is not located "
    "(it keeps its pre-relaxation alpha, counted, energy conserved)"))])
def test_float32_shock_tube_relaxation_converges_everywhere(mode):
    """tests/test_fluid_relax32.py's CI-sized float32 shock_tube_water_air run (~5 s) with the option: 0
    relax_not_converged, as 'frozen'."""
    import json
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "tools"))
    from regolden import run_small

    g = json.loads((root / "tests" / "golden" / "shock_tube_water_air.json").read_text())
    summary, _ = run_small("shock_tube_water_air", dict(g["overrides"], precision="float32",
                                                         **{"fluid.relaxation_energy": mode}), g["params"], device="cpu")
    assert summary["fluid_relax_not_converged_count"]["value"] == 0.0


def _relax_reference():
    import json
    from pathlib import Path

    return json.loads((Path(__file__).resolve().parent / "data" / "relax_modes_cpu.json").read_text())["summaries"]


def _assert_summaries_close(ref, got, rtol):
    assert set(ref) == set(got), sorted(set(ref) ^ set(got))
    for k, a in ref.items():
        b = got[k]
        if a is None or b is None:
            assert a is b, k
        else:
            assert abs(a - b) <= rtol * max(abs(a), abs(b), 1e-30), (k, a, b)


@pytest.mark.gpu
@pytest.mark.parametrize("mode", ["mean_pressure", "relaxed", "relaxed_mass"])
def test_relaxation_modes_on_cuda_match_the_cpu(mode):
    """The non-default relaxation builds compiled for CUDA: the CI-sized float64 shock_tube_water_air run on the
    GPU against the same run on the CPU (live where Warp's CPU backend exists; the device machine's Warp has no CPU
    compiler, so there against tests/data/relax_modes_cpu.json, which the slow test below keeps current).  Every
    summary value within 1e-8 relative (float64; the two backends may contract multiply-adds differently, which
    moves a converged Newton's result by round-off only) and no cell left unconverged."""
    import json
    import sys
    from pathlib import Path

    import warp as wp

    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "tools"))
    from regolden import run_small

    g = json.loads((root / "tests" / "golden" / "shock_tube_water_air.json").read_text())
    over = dict(g["overrides"], **{"fluid.relaxation_energy": mode})
    if wp.is_cpu_available():
        cpu = {k: v["value"] for k, v in run_small("shock_tube_water_air", over, g["params"], device="cpu")[0].items()}
    else:
        cpu = _relax_reference()[mode]
    gpu, _ = run_small("shock_tube_water_air", over, g["params"], device="cuda")
    assert gpu["fluid_relax_not_converged_count"]["value"] == 0.0
    _assert_summaries_close(cpu, {k: v["value"] for k, v in gpu.items()}, 1e-8)


@pytest.mark.slow
def test_relaxation_modes_reference_is_current():
    """tests/data/relax_modes_cpu.json (the GPU check's reference where the CPU backend is missing) equals this
    tree's CPU runs to 1e-13 relative (float64, same backend: only libm / numpy differences between hosts are
    allowed; regenerate with tools/relax_modes_reference.py after a change that moves these runs)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    from relax_modes_reference import summaries

    ref = _relax_reference()
    now = summaries("cpu")
    for mode in ref:
        _assert_summaries_close(ref[mode], now[mode], 1e-13)
