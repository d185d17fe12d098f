#!/usr/bin/env python3
"""How far each one-buffer stage path drifts from the split path, step by step (a race or a float32 term
shows at step 1, round-off amplified by limiters grows from ~1e-16).

The 64^2 two-material periodic bubble of tests/test_fluid_clock.py, float64, host loop: for each path the
max over variables of max |q - q_split| / max |q_split| after 1, 2, 4, 8, 16 and 24 steps (each path takes
its own dt from its own state, as the test does).  Prints one JSON object.
    python tools/fluid_path_diff.py --device cuda
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--precision", default="float64")
    ap.add_argument("--paths", nargs="+", default=["split_lean", "split_x", "pencil", "fused"])
    a = ap.parse_args(argv)
    import numpy as np
    from test_fluid_conservation import PERIODIC, _bubble_2d
    from gpucav.fluid.solver import FluidSolver

    marks = (1, 2, 4, 8, 16, 24)

    def run(path):
        sv = FluidSolver(_bubble_2d(PERIODIC, n=64), precision=a.precision, device=a.device)
        sv.set_path(path)
        st, other = sv.initial_state(), sv.new_state()
        out = {}
        for n in range(1, marks[-1] + 1):
            sv.step(st, other, sv.max_dt(0.5))
            st, other = other, st
            if n in marks:
                out[n] = st.q.numpy().copy()
        return out

    ref = run("split")
    res = {"device": a.device, "precision": a.precision, "steps": list(marks), "max_rel_diff": {}, "worst_var": {}}
    for path in a.paths:
        got = run(path)
        rel, var = [], []
        for n in marks:
            r, g = ref[n], got[n]
            scale = np.abs(r).reshape(r.shape[0], -1).max(axis=1) + 1e-300
            d = np.abs(g - r).reshape(r.shape[0], -1).max(axis=1) / scale
            rel.append(float(d.max()))
            var.append(int(d.argmax()))
        res["max_rel_diff"][path] = rel
        res["worst_var"][path] = var
    print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
