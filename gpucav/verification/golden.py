"""Golden summaries: each case's CI-sized run, stored with how it was made, and one tolerance table.

A golden file ``tests/golden/CASE.json`` holds the case's ``summary.json`` values of
a small run (``overrides`` are ``--set`` paths, ``params`` are ``--param``
keywords) plus the command, git commit, device, precision and package versions
that produced it, and the reason it was (re)generated.  ``tools/regolden.py``
writes them; ``tests/test_golden.py`` reruns each and compares with
:data:`TOLERANCES`.

The tolerance table is per quantity kind (picked from the summary key's unit
and name).  An unexplained difference is a bug: a change that moves a golden
on purpose regenerates it with ``--why``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerance:
    kind: str
    rtol: float
    atol: float
    why: str


#: First match wins: (kind, pattern on the summary key or None, only for cases with a coating, tolerance).
TOLERANCES: list[tuple[str, str | None, bool, Tolerance]] = [
    ("count", r"(^steps$|_count$|^floors?_|_floors$|substeps$|^particles$|conversions|events)", False,
     Tolerance("count", 0.0, 0.0, "integers: a count that moves means the run took another path")),
    ("mpm", None, True,
     Tolerance("mpm", 1e-9, 1e-30,
               "any value of a case with a coating: Taichi's CPU backend adds the particle-to-grid "
               "scatter with atomics in thread order, so float64 MPM runs differ in the last bits from "
               "run to run (measured 2e-15 relative on taylor_bar_copper, two threads); two-way "
               "coupling carries that into the fluid values. 1e-9 leaves room for the few hundred "
               "sub-steps of a CI-sized run to amplify it")),
    ("default", None, False,
     Tolerance("default", 1e-12, 1e-300,
               "float64 CPU runs of deterministic code (Warp's CPU backend runs a kernel on one "
               "thread, numpy and scipy are deterministic): a pure refactor reproduces them to "
               "round-off")),
]


def tolerance_for(key: str, has_coating: bool = False) -> Tolerance:
    for _kind, pattern, coating_only, tol in TOLERANCES:
        if pattern is not None and not re.search(pattern, key):
            continue
        if coating_only and not has_coating:
            continue
        return tol
    raise LookupError(key)  # unreachable: the last row matches everything


#: A CUDA run against the CPU float64 golden (tests/test_gpu_parity*.py): (kind, key pattern, tolerance).
_EVENTS = r"^fluid_(alpha|pressure|mass)_floor_count$|^fluid_relax_not_converged_count$"
_EVENTS_TOL = Tolerance(
    "gpu-events", 0.25, 8.0,
    "counted threshold events (a floor applied, a relaxation stalled): cells that sit at a floor (an alpha "
    "clipped to alpha_min stays there) cross it or not on last-bit differences, so nvcc's FMA contraction "
    "can flip single events where every value agrees to 1e-10. Seen: 118 vs 125 alpha floors (+6 %) on "
    "rayleigh_collapse_compressible (H200, e7500bb), but that run predates the numpy dispatch setting of "
    "tests/conftest.py, and a CPU host with numpy's AVX-512 kernels gives the same 125, so the difference "
    "may not be the GPU's; with the setting all 12 parity cases passed (H100, 8dea3e4). 25 % or 8 events: "
    "the run took the same path in bulk; tighten once a GPU run shows the counts equal")

GPU_TOLERANCES: dict[str, list[tuple[str, str | None, Tolerance]]] = {
    "float64": [
        ("events", _EVENTS, _EVENTS_TOL),
        ("count", TOLERANCES[0][1], Tolerance("count", 0.0, 0.0, "the same float64 arithmetic takes the same path")),
        ("default", None, Tolerance(
            "gpu-float64", 1e-7, 1e-300,
            "same float64 algorithm, but nvcc contracts a*b+c into FMAs and CUDA's transcendentals "
            "differ from the host libm in the last bit; a CI-sized run of a few tens of steps grows "
            "that to ~1e-10..1e-9 (1e-7 leaves room for the steep collapse cases)")),
    ],
    "float32": [
        ("events", _EVENTS, Tolerance(
            "gpu-events-float32", math.inf, math.inf,
            "reported, not compared: float32 resolves alpha near 1 only to 6e-8, so a trace phase at alpha_min = "
            "1e-8 is below its resolution and the floors a float64 run counts are not events of a float32 run "
            "(CPU float32: 0 alpha floors where the float64 golden of rayleigh_collapse_compressible has 118)")),
        ("count", TOLERANCES[0][1], Tolerance(
            "count-float32", 0.05, 1.0,
            "dt comes from the float32 CFL reduction, so the step count may differ by one")),
        ("default", None, Tolerance(
            "gpu-float32", 5e-3, 1e-30,
            "float32 keeps ~7 digits; differences of a pressure-relaxed, shock-capturing run of a few "
            "tens of steps against float64 are ~1e-5..1e-3 relative (quantities that are differences "
            "of nearly equal numbers, such as small errors against a reference, may be looser)")),
    ],
}


def compare(golden: dict[str, dict], now: dict[str, dict], has_coating: bool = False,
            gpu_precision: str | None = None, loose: tuple[str, ...] = ()) -> list[str]:
    """Every difference beyond its tolerance; ``gpu_precision`` ('float64'/'float32') selects the CUDA-vs-CPU
    table; keys matching a pattern in ``loose`` (e.g. error norms near zero) are only checked for finiteness."""
    """Every difference between two summaries ({key: {'value', 'unit'}}) beyond its tolerance."""
    problems = []
    for key in sorted(set(golden) | set(now)):
        if key not in now:
            problems.append(f"{key}: in the golden, missing now")
            continue
        if key not in golden:
            problems.append(f"{key}: new key (value {now[key].get('value')!r}); regenerate the golden")
            continue
        g, n = golden[key], now[key]
        if g.get("unit") != n.get("unit"):
            problems.append(f"{key}: unit {g.get('unit')!r} -> {n.get('unit')!r}")
        gv, nv = g.get("value"), n.get("value")
        if gv is None or nv is None:  # non-finite values are stored as null
            if (gv is None) != (nv is None):
                problems.append(f"{key}: {gv!r} -> {nv!r}")
            continue
        if any(re.search(pat, key) for pat in loose):
            continue
        tol = tolerance_for(key, has_coating) if gpu_precision is None else _gpu_tolerance(key, gpu_precision)
        if not math.isclose(float(nv), float(gv), rel_tol=tol.rtol, abs_tol=tol.atol):
            rel = abs(nv - gv) / max(abs(gv), 1e-300)
            problems.append(f"{key}: {gv!r} -> {nv!r} (rel {rel:.2e} > {tol.rtol:g}, kind {tol.kind}: {tol.why})")
    return problems


def _gpu_tolerance(key: str, precision: str) -> Tolerance:
    for _kind, pattern, tol in GPU_TOLERANCES[precision]:
        if pattern is None or re.search(pattern, key):
            return tol
    raise LookupError(key)
