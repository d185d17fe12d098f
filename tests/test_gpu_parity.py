"""GPU parity: each module's smallest cases run on CUDA and are compared with the CPU float64 golden
(tests/golden/CASE.json) within GPU_TOLERANCES of gpucav/verification/golden.py (float64 and float32).

Skipped without a CUDA device; run on the device machine (`tools/gpu_session.sh` with GPU_TESTS=1).
The coating (Taichi) cases have their own file, tests/test_gpu_parity_coating.py.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

from regolden import run_small  # noqa: E402

from gpucav.verification.golden import compare  # noqa: E402

#: the smallest case of each Warp module (fluid 1D / r-z / 3D, the 3D BEM's Warp influence kernels),
#: with the keys that are differences of nearly equal numbers (checked for finiteness only in float32)
CASES = {
    "sod": (r"error|L1", ),
    "shock_tube_water_air": (r"error|L1|order", ),
    "rayleigh_collapse_compressible": (r"error|over_", ),
    "fig07_strong_collapse_wall": (),
    "rayleigh_collapse_compressible_3d": (r"error|over_", ),
    "fig16_shear_thin": (),
}


@pytest.mark.gpu
@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("name", list(CASES))
def test_cuda_summary_matches_cpu_golden(name, precision):
    golden = json.loads((ROOT / "tests" / "golden" / f"{name}.json").read_text())
    overrides = dict(golden["overrides"], precision=precision)
    summary, case = run_small(name, overrides, golden["params"], device="cuda")
    loose = CASES[name] if precision == "float32" else ()
    problems = compare(golden["summary"], summary, gpu_precision=precision, loose=loose)
    assert not problems, f"{name} on CUDA, {precision}:\n" + "\n".join(problems)
