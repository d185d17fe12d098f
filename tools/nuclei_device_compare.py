#!/usr/bin/env python3
"""The nuclei's sample and deposit on one device against another (default: CUDA against the CPU), on the
folded multi-nucleus set-ups of tools/nuclei_bitwise_digest.py: a check for the GPU-only faults the CPU tests
cannot see (an uninitialised or stale buffer read, an index past a table or a mirror, a race), which show as
O(1) differences, while the two devices' round-off (exp / pow ulps, FMA contraction) stays far below.

    python tools/nuclei_device_compare.py                  # cuda vs cpu, 2 coupled steps per scenario
    python tools/nuclei_device_compare.py --a cpu --b cpu  # smoke run (0 everywhere)

Per scenario and array: max |a - b| / max |b| after the steps (each device takes its own dt, the same to
round-off; fluid_qV: conserved variable V on its own scale).  FAIL when above --tol-f64 (float64 fluid; default
1e-5) or --tol-f32 (float32 fluid; default 1e-3).  Round-off alone is ~1e-14 (float64) / ~1e-6 (float32), but a
round-off difference can flip a discrete choice (an accepted / rejected Dormand-Prince sub-step at rtol 1e-6, a
limiter branch) and move a value by up to ~rtol: the bounds sit above that and far below the O(1e-2 .. 1) of a
wrong term; they are chosen, not derived.  Prints one JSON object; exit 1 on a FAIL.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

ARRAYS = ("p_new", "u_s", "gp_s", "om_s", "a_s", "field", "sigma", "znorm", "R", "Rd", "pos", "vel")


def run(name: str, device: str, steps: int):
    import numpy as np

    from nuclei_bitwise_digest import SCENARIOS
    from gpucav.benches.nuclei import advance_coupled
    from gpucav.device import select
    from gpucav.fluid.adapter import make_module as make_fluid
    from gpucav.nuclei.adapter import make_module as make_nuclei

    case = SCENARIOS[name]()
    dev = select(device)
    fl, nu = make_fluid(case, dev), make_nuclei(case, dev)
    nu.couple(fl)
    t = 0.0
    for _ in range(steps):
        t += advance_coupled(fl, nu, t)
    s = nu.solver
    out = {a: np.array(getattr(s, a).numpy(), dtype=np.float64) for a in ARRAYS}
    q = np.array(fl.state.q.numpy(), dtype=np.float64)
    out.update({f"fluid_q{v}": q[v] for v in range(q.shape[0])})  # each conserved variable on its own scale
    return out, t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", default="cuda")
    ap.add_argument("--b", default="cpu")
    ap.add_argument("--steps", type=int, default=2)
    ap.add_argument("--tol-f64", type=float, default=1e-5)
    ap.add_argument("--tol-f32", type=float, default=1e-3)
    a = ap.parse_args(argv)
    import numpy as np

    from nuclei_bitwise_digest import SCENARIOS

    res, bad = {"a": a.a, "b": a.b, "steps": a.steps}, []
    for name in SCENARIOS:
        (xa, ta), (xb, tb) = run(name, a.a, a.steps), run(name, a.b, a.steps)
        tol = a.tol_f32 if "f32" in name else a.tol_f64
        row = {"t_rel_diff": abs(ta - tb) / abs(tb), "tol": tol}
        for k in xa:
            scale = float(np.abs(xb[k]).max())
            d = float(np.abs(xa[k] - xb[k]).max()) / scale if scale > 0 else float(np.abs(xa[k]).max())
            row[k] = d
            if not d <= tol:  # NaN fails too
                bad.append(f"{name}:{k}")
            if k in ("p_new", "gp_s", "om_s", "field") and not scale > 0:
                bad.append(f"{name}:{k} all zero (the comparison would be vacuous)")
        res[name] = row
    res["fail"] = bad
    print(json.dumps(res, indent=1))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
