"""Golden summaries: every case's CI-sized run against the summary stored in tests/golden/CASE.json.

The goldens were made from main 8fae1ba before the issue-9 refactor (``tools/regolden.py``
records command, commit, device, precision and versions in each file); the tolerance of
each quantity kind, with its reason, is the table in ``gpucav/verification/golden.py``
(float64 CPU: 1e-12 relative; cases with a coating 1e-9, Taichi's atomics; counts exact).
A golden that moves on purpose is regenerated with ``tools/regolden.py CASE --why "..."``.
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

GOLDEN = sorted((ROOT / "tests" / "golden").glob("*.json"))
#: the CI-sized runs that cost more than ~10 s on 2 cores run with the slow studies
SLOW = {"fig06_wall_pressure_link": "the BEM phase runs ~700 steps to the hand-off before any fluid step"}


def _params():
    for path in GOLDEN:
        marks = [pytest.mark.slow] if path.stem in SLOW else []
        yield pytest.param(path, id=path.stem, marks=marks)


def test_every_case_has_a_golden():
    cases = {p.stem for p in (ROOT / "cases").glob("*.py") if not p.stem.startswith("_")}
    missing = sorted(cases - {p.stem for p in GOLDEN})
    assert not missing, f"cases without a golden summary (tools/regolden.py CASE --why ...): {missing}"


@pytest.mark.parametrize("path", list(_params()))
def test_golden_summary(path):
    golden = json.loads(path.read_text())
    assert golden["device"] == "cpu" and golden["summary"], path.name
    summary, case = run_small(golden["case"], golden["overrides"], golden["params"])
    problems = compare(golden["summary"], summary, case.coating is not None)
    assert not problems, f"{path.stem} ({golden['command']}):\n" + "\n".join(problems)


def test_compare_flags_a_change():
    """The comparison is not vacuous: a 1e-10 change of a float64 value and a changed count are caught,
    round-off (1e-14) is not."""
    g = {"p": {"value": 1.0e6, "unit": "Pa"}, "steps": {"value": 10.0, "unit": "1"}}
    assert compare(g, {"p": {"value": 1.0e6 * (1 + 1e-14), "unit": "Pa"}, "steps": g["steps"]}) == []
    assert compare(g, {"p": {"value": 1.0e6 * (1 + 1e-10), "unit": "Pa"}, "steps": g["steps"]})
    assert compare(g, {"p": g["p"], "steps": {"value": 11.0, "unit": "1"}})
    assert compare(g, {"p": g["p"]})  # a key that disappears
