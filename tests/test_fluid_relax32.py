"""Float32 pressure relaxation (kernels/fluid/relax.py): cells with a trace phase at alpha_min converge.

Before the float32 rules of relax_cell (see its module docstring) the CI-sized float32 shock_tube_water_air run
reported 36 relax_not_converged cells on the CPU (41 on an H200), float64 0: a trace phase at alpha_min = 1e-8
is below float32's resolution of 1, the other phase's v sat exactly on the bracket end 1/(alpha rho), and the
bracket test cut every Newton step to lam = 0.  The conserved vectors below are six of those cells, taken from
that run (float32 values, exact in float64 too).
"""
import json
from pathlib import Path

import numpy as np

from test_fluid_helpers import AIR, WATER_STIFFENED
from gpucav.fluid.options import AxisConfig, FluidConfig, Geometry
from gpucav.fluid.solver import FluidSolver

ROOT = Path(__file__).resolve().parents[1]

#: (alpha_w, alpha_a, (alpha rho)_w, (alpha rho)_a, (alpha rho e)_w, (alpha rho e)_a, rho u, E): five water cells
#: with air at ~1e-8 (the mixture pressure p_hat from E is up to 20 % off the water's own), one air cell with
#: water at 1e-8
STALLED = np.array([
    [1.000000000e+00, 1.309139286e-08, 8.796849365e+02, 4.241247495e-07, 8.802241280e+08, 2.268340302e+01,
     2.564548125e+05, 9.404931840e+08],
    [1.000000000e+00, 1.045040854e-08, 9.752243652e+02, 4.876553703e-07, 1.021899520e+09, 2.381927109e+01,
     6.254361719e+04, 1.027127488e+09],
    [1.000000000e+00, 1.000009586e-08, 9.999818726e+02, 4.999909606e-07, 1.070550784e+09, 2.499926949e+01,
     4.796464920e+01, 1.070550784e+09],
    [1.000000000e+00, 1.043027797e-08, 9.153392334e+02, 4.580328437e-07, 9.216211200e+08, 1.696630287e+01,
     1.930147656e+05, 9.415291520e+08],
    [1.000000000e+00, 2.248066089e-08, 8.489737549e+02, 4.271072385e-07, 8.307687680e+08, 1.365161991e+01,
     3.194834688e+05, 8.906055680e+08],
    [1.000012517e-08, 1.000000000e+00, 1.000014527e-05, 5.000093079e+01, 7.765157700e+00, 2.500065000e+05,
     4.933626950e-02, 2.500142812e+05],
]).T


def _relaxed(precision):
    n = STALLED.shape[1]
    cfg = FluidConfig(geometry=Geometry.ONE_D, axes=(AxisConfig(0.0, 1.0, n),), materials=(WATER_STIFFENED, AIR))
    s = FluidSolver(cfg, precision=precision)
    st = s.state_from_interior(STALLED.astype(s.np_real)[:, None, None, :])
    return s.grid.interior(st.q.numpy())[:, 0, 0, :].astype(np.float64), s.counter_values()


def test_float32_trace_phase_cells_converge_like_float64():
    """The six cells (all six not converged before the float32 rules) converge in float32, and the relaxed
    state is float64's: the trace phase's alpha to 1e-3 relative (measured 1.5e-6 here; before: 0.61 .. 1.0 of
    float64's, the cell kept its pre-relaxation alpha), the dominant phase's to 1e-6 (float32 rounding of a
    value near 1), its phase energy to 1e-5 (measured 1e-7).  Float64 converges there as before."""
    q32, c32 = _relaxed("float32")
    q64, c64 = _relaxed("float64")
    assert c64["relax_not_converged"] == 0
    assert c32["relax_not_converged"] == 0, c32
    trace = np.argmin(q64[:2], axis=0)
    cells = np.arange(q64.shape[1])
    np.testing.assert_allclose(q32[trace, cells], q64[trace, cells], rtol=1e-3)
    np.testing.assert_allclose(q32[1 - trace, cells], q64[1 - trace, cells], rtol=1e-6)
    np.testing.assert_allclose(q32[4 + (1 - trace), cells], q64[4 + (1 - trace), cells], rtol=1e-5)


def test_float32_shock_tube_relaxation_converges_everywhere():
    """The CI-sized float32 shock_tube_water_air run (the golden's overrides, ~5 s): 0 relax_not_converged
    (36 before the float32 rules; float64: 0)."""
    import sys
    sys.path.insert(0, str(ROOT / "tools"))
    from regolden import run_small

    g = json.loads((ROOT / "tests" / "golden" / "shock_tube_water_air.json").read_text())
    summary, _ = run_small("shock_tube_water_air", dict(g["overrides"], precision="float32"), g["params"],
                           device="cpu")
    assert summary["fluid_relax_not_converged_count"]["value"] == 0.0
