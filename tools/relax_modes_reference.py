"""Write tests/data/relax_modes_cpu.json: the CPU float64 summaries of the CI-sized shock_tube_water_air run
(tests/golden/shock_tube_water_air.json's overrides and params) in each non-default relaxation mode.

The device machine's Warp has no CPU compiler, so tests/test_relax_energy.py's CUDA check compares against this
file there (and against a live CPU run where the CPU backend exists); the slow test
test_relaxation_modes_reference_is_current checks the file against the CPU.  Rerun after a change that moves
these runs:  .venv/bin/python tools/relax_modes_reference.py
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "data" / "relax_modes_cpu.json"
MODES = ("mean_pressure", "relaxed", "relaxed_mass")


def summaries(device: str = "cpu") -> dict:
    sys.path.insert(0, str(ROOT / "tools"))
    from regolden import run_small

    g = json.loads((ROOT / "tests" / "golden" / "shock_tube_water_air.json").read_text())
    out = {}
    for mode in MODES:
        over = dict(g["overrides"], **{"fluid.relaxation_energy": mode})
        s, _ = run_small("shock_tube_water_air", over, g["params"], device=device)
        out[mode] = {k: v["value"] for k, v in s.items()}
    return out


def main() -> int:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                                text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    data = {"about": "CPU float64 summaries of shock_tube_water_air (CI size) per relaxation mode; "
                     "written by tools/relax_modes_reference.py", "commit": commit, "summaries": summaries()}
    OUT.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)} (commit {commit})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
