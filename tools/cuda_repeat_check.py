"""Does a fluid run repeat bit for bit on one device, in one process and across processes?

Found on an H200 (6091624, 2026-12-25): tests/test_sweep.py's one-GPU check failed for its second point (sod,
time.cfl = 0.5): the sweep worker's summary and the same point run in the test process differed in the
grid-convergence sub-runs only (the N/2 and N/4 tubes of gpucav.fluid.reports._grid_convergence, relative
5e-16), the main run's keys equal.  This tool runs sod on DEVICE in this process for the CFL numbers given (in
that order, each twice), then the same in a fresh subprocess, and prints every summary key that differs
between any two runs of the same CFL.  Exit 0: all repeat bitwise; 1: some differ.

    python tools/cuda_repeat_check.py --device cuda --cfl 0.4 0.5
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path


def run_all(device: str, cfls: list[float], out: Path, tag: str) -> dict[str, dict]:
    from gpucav.cli import main
    res = {}
    for rep in range(2):
        for c in cfls:
            d = out / f"{tag}_cfl{c}_rep{rep}"
            rc = main(["run", "sod", "--device", device, "--set", "output.plots=false", "--set", "output.vtk_frames=0",
                       "--set", f"time.cfl={c}", "--out", str(d), "--no-progress"])
            assert rc == 0, (c, rc)
            res[f"{tag} cfl={c} rep{rep}"] = json.loads((d / "summary.json").read_text())
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--cfl", type=float, nargs="+", default=[0.4, 0.5])
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        res = run_all(a.device, a.cfl, Path(a.child), "fresh")
        (Path(a.child) / "child.json").write_text(json.dumps(res))
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        res = run_all(a.device, a.cfl, out, "same")
        subprocess.run([sys.executable, __file__, "--device", a.device, "--cfl", *map(str, a.cfl), "--child", tmp],
                       check=True)
        res.update(json.loads((out / "child.json").read_text()))
    bad = 0
    for c in a.cfl:
        runs = {k: v for k, v in res.items() if f"cfl={c} " in k}
        names = list(runs)
        ref = runs[names[0]]
        for n in names[1:]:
            keys = list(ref) + [k for k in runs[n] if k not in ref]  # a key in one summary only differs too
            diff = [(k, ref.get(k, {}).get("value", "(missing)"), runs[n].get(k, {}).get("value", "(missing)"))
                    for k in keys if ref.get(k) != runs[n].get(k)]
            bad += bool(diff)
            print(f"cfl {c}: {names[0]} vs {n}: {'bitwise' if not diff else f'{len(diff)} keys differ'}")
            for k, x, y in diff:
                print(f"    {k}: {x!r} vs {y!r}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
