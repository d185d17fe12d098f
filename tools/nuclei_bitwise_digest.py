#!/usr/bin/env python3
"""Byte digests of a few coupled fluid + nuclei steps on the CPU, to prove that a rewrite of the nuclei kernels is
bitwise neutral: save the digests before the change, check them after.

    python tools/nuclei_bitwise_digest.py --save /tmp/before.json [--goldens]
    python tools/nuclei_bitwise_digest.py --check /tmp/before.json [--goldens]

Scenarios (gpucav/benches/nuclei.py's bench_case on a small grid, advance_coupled steps, the run loop's order):

* ``faces_f64_kw15``: float64 fluid, kernel_width 1.5 (stencils of +-5 cells), symmetry planes at x_lo and z_lo,
  walls at x_hi, y_lo, z_hi, a far field at y_hi, nuclei in the corner box next to them (folded stencils, mirror
  signs, nuclei on no plane);
* ``bench_f32_kw1``: the bench's set-up (float32 fluid, kernel_width 1, far-field sides), more nuclei.

Each digest is the sha256 of the bytes of every nuclei state array, the last samples (p_new, u_s, gp_s, om_s,
a_s), the deposited field, sigma / znorm and the fluid's conserved state.  ``--goldens`` adds the CI-sized
runs of the quick nuclei goldens (tools/regolden.py run_small) with every summary value written exactly
(float.hex): a bitwise summary comparison, stricter than tests/test_golden.py's 1e-12.
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4 AVX512_ICL AVX512_SPR")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

import numpy as np  # noqa: E402

from gpucav.benches.nuclei import advance_coupled, bench_case  # noqa: E402
from gpucav.fluid.adapter import make_module as make_fluid  # noqa: E402
from gpucav.fluid.options import Boundary, BoundaryConfig  # noqa: E402
from gpucav.nuclei.adapter import make_module as make_nuclei  # noqa: E402
from gpucav.nuclei.solver import STATE_FIELDS  # noqa: E402

ARRAYS = STATE_FIELDS + ("p_new", "u_s", "gp_s", "om_s", "a_s", "field", "sigma", "znorm")
#: quick nuclei goldens (CI-sized run seconds on 2 cores): 3D octant, lattice layer, cloud octant, r-z jet
GOLDENS = ("nuclei_single_bubble", "nuclei_sound_speed", "bubble_cloud_collapse", "fig13_cavitating_jet")


def _faces_case():
    case = bench_case(16, 60, precision="float64", kernel_width=1.5)
    L = case.fluid.axes[0].hi
    s, w, f = Boundary.SYMMETRY, Boundary.WALL, Boundary.FAR_FIELD
    region = dataclasses.replace(case.nuclei.regions[0], lo=(0.0, 0.0, 0.55 * L), hi=(0.35 * L, 0.3 * L, L))
    return dataclasses.replace(
        case, fluid=dataclasses.replace(case.fluid, boundaries=BoundaryConfig(x_lo=s, x_hi=w, y_lo=w, y_hi=f,
                                                                               z_lo=s, z_hi=w)),
        nuclei=dataclasses.replace(case.nuclei, regions=(region,)))


SCENARIOS = {"faces_f64_kw15": _faces_case, "bench_f32_kw1": lambda: bench_case(16, 300)}


def digest_scenario(name: str, steps: int) -> dict[str, str]:
    case = SCENARIOS[name]()
    fl = make_fluid(case, "cpu")
    nu = make_nuclei(case, "cpu")
    nu.couple(fl)
    t = 0.0
    for _ in range(steps):
        t += advance_coupled(fl, nu, t)
    s = nu.solver
    out = {a: hashlib.sha256(np.ascontiguousarray(getattr(s, a).numpy()).tobytes()).hexdigest()[:24] for a in ARRAYS}
    out["fluid_q"] = hashlib.sha256(np.ascontiguousarray(fl.state.q.numpy()).tobytes()).hexdigest()[:24]
    out["t"] = float(t).hex()
    out["field_abs_max"] = float(np.abs(s.field.numpy()).max())  # non-vacuous: the nuclei did deposit
    return out


def digest_golden(name: str) -> dict[str, str]:
    from regolden import run_small  # noqa: PLC0415

    g = json.loads((ROOT / "tests" / "golden" / f"{name}.json").read_text())
    summary, _ = run_small(g["case"], g["overrides"], g["params"])
    return {k: (None if v["value"] is None else float(v["value"]).hex()) for k, v in summary.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--save", default="")
    ap.add_argument("--check", default="")
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--goldens", action="store_true")
    a = ap.parse_args(argv)
    res = {name: digest_scenario(name, a.steps) for name in SCENARIOS}
    if a.goldens:
        res.update({f"golden:{g}": digest_golden(g) for g in GOLDENS})
    if a.save:
        Path(a.save).write_text(json.dumps(res, indent=1))
        print(json.dumps(res, indent=1))
    if a.check:
        ref = json.loads(Path(a.check).read_text())
        bad = [(s, k) for s in res if s in ref for k in set(res[s]) | set(ref[s]) if res[s].get(k) != ref[s].get(k)]
        missing = [s for s in res if s not in ref]
        for s, k in bad:
            print(f"DIFFERS {s}: {k}: {ref[s].get(k)} -> {res[s].get(k)}")
        print(f"{len(res) - len(missing)} scenarios compared, {len(bad)} values differ, not in the reference: {missing}")
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
