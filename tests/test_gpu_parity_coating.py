"""GPU parity of the coating MPM: the smallest coating cases on CUDA (Taichi arch cuda), float64
and float32, against the CPU golden summaries in tests/golden/, and the 3D quarter domain (no
golden: its CPU run is made in the test) because only the GPU runs the unrolled 3D stencils.
Skipped without CUDA (tests/conftest.py).  Run on the device machine:

    GPU_TESTS=1 tools/gpu_session.sh      (or: python -m pytest -q -m gpu tests/test_gpu_parity_coating.py)

Tolerance table (relative, per summary value; atol as stated):

* float64: rtol 1e-8, counts exact.  The CPU goldens themselves move by up to 1.5e-12
  run to run (Taichi's CPU atomics add the particle-to-grid scatter in thread order;
  measured on fig28_al7075_plate), and the unified kernels differ from the goldens by up to
  7.6e-12 (fig34_vs_coating_pit: LLVM fast-math code generation, bitwise equal with
  fast_math off).  On the GPU the scatter order is another one again and CUDA's libdevice
  exp/log/pow/atan2 differ from the CPU's libm in the last bit; a few hundred sub-steps
  amplify that to ~1e-11..1e-10.  1e-8 leaves two decades and still catches any real
  kernel difference (a wrong term moves these values by > 1e-4).
* float32: rtol 1e-2, and lengths [m] also atol = one float32 ulp of the layer thickness per
  MPM sub-step.  A pit is a difference of particle positions (z_top against the thickness),
  and every sub-step adds v dt to z in float32, rounding by up to half an ulp; when v dt is
  only a few ulps (a nm pit on a 100 um layer) the rounding is biased, so the error grows
  with the sub-step count, not relatively.  Measured on the CPU in float32 against the
  float64 goldens: fig34 pit 3.04e-9 vs 3.55e-9 m (-14 %, 70 ulps, bound 216 ulps = 1.6e-9 m);
  coating_p_wave's 1e-9 m pit is below its bound (62 ulps of 1 mm = 7e-9 m): float32 cannot
  resolve it and that value is checked only for sign and size.  Other values (plastic strain,
  Taylor-bar ratios, energies, temperature): measured within 3.4e-4 in float32 on the CPU;
  rtol 1e-2 is what float32 keeps over ~10^2 sub-steps of increments 10^3..10^5 times smaller
  than the state, and still catches a wrong term, sign or factor.  The peak's height fraction
  within two particle rows; particle counts exact, sub-step counts within 2 % (the CFL count
  follows the float32 max |v|).

Open (par28 notes): fig28_al7075_plate / float32 fails on an H100 at 962dced, pit_radius 6.008e-5 m
against the golden's 6.119e-5 (-1.81 %).  pit_radius (where the fibres' plastic shortening falls to
half the centre's) is not a round-off-level quantity here: the centre fibre's shortening is 113 nm,
and on the CPU in float32 pit_radius is +0.45..+0.52 % of the golden under every round-off change tried
(run to run, 1 or 2 threads, fast_math off, the load scaled by 1 +- 1e-7..1e-5), +0.36 % with 2 % more
sub-steps; the rtol stays.  Until a GPU run of tools/fig28_precision_probe.py says where the CUDA float32
difference comes from, this failure is a finding, not noise.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from gpucav import cases
from gpucav.coating.options import (CoatingConfig, Geometry, LoadConfig, MaterialConfig, MaterialModel, Preset,
                                    Temporal)
from gpucav.config import Case, OutputConfig, Precision, TimeConfig
from gpucav.device import select
from gpucav.simulation import build_simulation

pytestmark = pytest.mark.gpu

GOLDEN = Path(__file__).resolve().parent / "golden"
#: the smallest coating-only cases: r-z Johnson-Cook pit, r-z elastic pit, plane strain P wave,
#: the Taylor bar (contact wall, initial velocity) and the Al plate on the Kelvin (spring-dashpot) bed
CASES = ("fig29_polyurea_500MPa", "fig34_vs_coating_pit", "coating_p_wave", "taylor_bar_copper",
         "fig28_al7075_plate")
RTOL = {"float64": 1e-8, "float32": 1e-2}


def _summary(case, device) -> dict[str, tuple[float, str]]:
    sim = build_simulation(case, device)
    sim.advance()
    return {k: (float(v), u) for k, (v, u) in sim.summary().items()}


def _problems(ref: dict, now: dict, precision: str, coating: CoatingConfig) -> list[str]:
    rtol = RTOL[precision]
    rows = 1.0 / (coating.cells_across * coating.particles_per_cell)
    substeps = ref.get("mpm_substeps", (1.0, "1"))[0]
    out = []
    for key in sorted(set(ref) | set(now)):
        if key not in ref or key not in now:
            out.append(f"{key}: only in {'the reference' if key in ref else 'the GPU run'}")
            continue
        (a, unit), (b, _) = ref[key], now[key]
        if a is None or not math.isfinite(a):
            continue
        if key in ("particles", "steps"):
            ok = a == b
        elif key.endswith("substeps"):
            ok = a == b if precision == "float64" else abs(b - a) <= 0.02 * a
        elif key.endswith("_height"):
            ok = math.isclose(b, a, rel_tol=rtol, abs_tol=0.0 if precision == "float64" else 2.0 * rows)
        elif unit.startswith("m") and not unit.startswith("m^") and precision == "float32":
            ulp = 2.0 ** (math.floor(math.log2(coating.thickness)) - 23)  # float32 ulp of the thickness
            ok = math.isclose(b, a, rel_tol=rtol, abs_tol=substeps * ulp)
        else:
            ok = math.isclose(b, a, rel_tol=rtol, abs_tol=1e-300)
        if not ok:
            out.append(f"{key}: reference {a!r}, GPU {b!r} (rel {abs(b - a) / max(abs(a), 1e-300):.2e}, "
                       f"{precision} rtol {rtol:g})")
    return out


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("name", CASES)
def test_coating_case_on_cuda_matches_cpu_golden(name, precision):
    golden = json.loads((GOLDEN / f"{name}.json").read_text())
    case = cases.build(name, {**golden.get("overrides", {}), "precision": precision}, golden.get("params", {}))
    now = _summary(case, select("cuda"))
    ref = {k: (v["value"], v["unit"]) for k, v in golden["summary"].items()}
    probs = _problems(ref, now, precision, case.coating)
    assert not probs, "\n".join(probs)


def _case_3d(precision: str) -> Case:
    cfg = CoatingConfig(geometry=Geometry.THREE_D, thickness=40e-6, width=60e-6, cells_across=4,
                        material=MaterialConfig(model=MaterialModel.JOHNSON_COOK, preset=Preset.POLYUREA),
                        load=LoadConfig(amplitude=300e6, radius=30e-6, temporal=Temporal.HALF_SINE, duration=0.2e-6))
    return Case(name="gpu3d", precision=Precision(precision), time=TimeConfig(t_end=1e-7),
                output=OutputConfig(samples=3, checkpoints=0, vtk_frames=0, plots=False), coating=cfg)


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_coating_3d_on_cuda_matches_cpu(precision):
    """3D Johnson-Cook pit (quarter domain, 1536 particles): the CPU run (runtime 27-node loops,
    float64) is the reference for the CUDA run (unrolled stencils), same tolerance table."""
    ref = _summary(_case_3d("float64"), select("cpu"))
    now = _summary(_case_3d(precision), select("cuda"))
    assert ref["max_plastic_strain"][0] > 0 and np.isfinite(ref["max_pit_depth"][0])
    probs = _problems(ref, now, precision, _case_3d(precision).coating)
    assert not probs, "\n".join(probs)
