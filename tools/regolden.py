#!/usr/bin/env python3
"""Regenerate one case's golden summary: ``tools/regolden.py CASE --why "..." [--set k=v ...] [--param k=v ...]``.

The CI-sized run is the case with the golden's stored ``overrides``/``params``
(or those given here, for a new golden), on the CPU in the case's precision.
Writes ``tests/golden/CASE.json`` with the summary, the equivalent command, the
git commit, device, precision, versions and the reason.  ``--check`` reruns and
compares with the stored golden without writing (what tests/test_golden.py does).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

# the numpy dispatch of the test suite (tests/conftest.py says why): set before numpy is imported
os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4 AVX512_ICL AVX512_SPR")

from gpucav import __version__, cases
from gpucav.device import select
from gpucav.io import atomic
from gpucav.runner import _versions, git_hash
from gpucav.simulation import build_simulation
from gpucav.verification.golden import compare

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "golden"


def run_small(name: str, overrides: dict[str, str], params: dict[str, str],
              device: str = "cpu") -> tuple[dict, object]:
    """The golden's run: build, advance to t_end, summary as {key: {'value', 'unit'}} (non-finite -> None)."""
    case = cases.build(name, overrides, params)
    sim = build_simulation(case, select(device))
    sim.advance()
    summary = {k: {"value": (float(v) if v == v and abs(float(v)) != float("inf") else None), "unit": u}
               for k, (v, u) in sim.summary().items()}
    return summary, case


def command(name: str, overrides: dict, params: dict) -> str:
    parts = ["gpucav run", name, "--device cpu"]
    parts += [f"--set {k}={v}" for k, v in overrides.items()]
    parts += [f"--param {k}={v}" for k, v in params.items()]
    return " ".join(parts)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case")
    ap.add_argument("--why", help="reason for (re)generating; required unless --check")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--check", action="store_true", help="compare with the stored golden, write nothing")
    a = ap.parse_args(argv)

    path = GOLDEN / f"{a.case}.json"
    old = json.loads(path.read_text()) if path.exists() else {}
    overrides = cases.parse_sets(a.set) if a.set else old.get("overrides", {})
    params = cases.parse_sets(a.param) if a.param else old.get("params", {})
    t0 = time.perf_counter()
    summary, case = run_small(a.case, overrides, params)
    wall = time.perf_counter() - t0
    if a.check:
        problems = compare(old.get("summary", {}), summary, case.coating is not None)
        print("\n".join(problems) or f"{a.case}: matches ({wall:.1f} s)")
        return 1 if problems else 0
    if not a.why:
        ap.error("--why is required when writing a golden")
    data = {
        "case": a.case, "overrides": overrides, "params": params,
        "command": command(a.case, overrides, params),
        "commit": git_hash(), "device": "cpu", "precision": case.precision.value,
        "modules": [m for m in ("bubble", "fluid", "bem", "coating") if getattr(case, m) is not None],
        "versions": {"gpucav": __version__, "python": sys.version.split()[0], **_versions()},
        "made": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "why": a.why,
        "wall_seconds": round(wall, 2), "summary": summary,
    }
    atomic.write_json(path, data)
    print(f"wrote {path.relative_to(ROOT)} ({len(summary)} keys, {wall:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
