"""Compare two gpucav runs of one case (e.g. 1 rank and N MPI ranks): summary, series, final fluid state and
every nuclei array of the final checkpoint; prints what is bitwise equal and the largest relative difference
of what is not.  ``python tools/mpi_compare.py RUN_A RUN_B`` (exit code 1 when anything differs)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from gpucav.io import h5


def summary(out: Path) -> dict:
    return {k: v["value"] for k, v in json.loads((out / "summary.json").read_text()).items()}


def fluid_q(state: dict) -> np.ndarray:
    """Interior conserved state (v, k, j, i) of a one-rank checkpoint or of an MPI one's pieces."""
    if "fluid/block_pieces" not in state:
        q = state["fluid/q"]
        return q[(slice(None),) + tuple(slice(2, -2) if s > 1 else slice(None) for s in q.shape[1:])]
    pieces = state["fluid/block_pieces"]
    n = list(np.max([p["block_hi"] for p in pieces], axis=0)) + [1, 1]
    out = np.full((pieces[0]["block_q"].shape[0], n[2], n[1], n[0]), np.nan)
    for p in pieces:
        lo = list(p["block_lo"]) + [0, 0]
        hi = list(p["block_hi"]) + [1, 1]
        out[:, lo[2]:hi[2], lo[1]:hi[1], lo[0]:hi[0]] = p["block_q"].reshape(out[:, lo[2]:hi[2], lo[1]:hi[1], lo[0]:hi[0]].shape)
    return out


def rel(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return float("inf")
    m = np.isfinite(a) & np.isfinite(b)
    scale = max(float(np.max(np.abs(a[m]))) if m.any() else 0.0, 1e-300)
    return float(np.max(np.abs(a[m] - b[m]))) / scale if m.any() else 0.0


def main(a: Path, b: Path) -> int:
    bad = 0
    sa, sb = summary(a), summary(b)
    diff = {k: (sa[k], sb.get(k)) for k in sa if sa[k] != sb.get(k)}
    print(f"summary: {'bitwise' if not diff else f'{len(diff)} keys differ'}", list(diff.items())[:6])
    bad += bool(diff)
    A, _ = h5.read_checkpoint(a / "checkpoints" / "final.h5")
    B, _ = h5.read_checkpoint(b / "checkpoints" / "final.h5")
    qa, qb = fluid_q(A), fluid_q(B)
    same = np.array_equal(qa, qb)
    print(f"fluid q: {'bitwise' if same else f'max |dq| / max |q| = {rel(qa, qb):.3g}'}")
    bad += not same
    keys = sorted(k for k in set(A) | set(B) if k.startswith("nuclei/"))
    differ = [k for k in keys if not (k in A and k in B and np.array_equal(np.asarray(A[k]), np.asarray(B[k]), equal_nan=True))]
    print(f"nuclei arrays: {len(keys) - len(differ)} of {len(keys)} bitwise", {k: rel(A.get(k, np.nan), B.get(k, np.nan)) for k in differ})
    bad += bool(differ)
    ra, rb = h5.read_series(a / "series.h5"), h5.read_series(b / "series.h5")
    sd = [k for k in set(ra) | set(rb) if not (k in ra and k in rb and np.array_equal(ra[k], rb[k], equal_nan=True))]
    print(f"series: {len(ra) - len(sd)} of {len(ra)} bitwise", {k: rel(ra.get(k, np.nan), rb.get(k, np.nan)) for k in sd[:6]})
    bad += bool(sd)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]), Path(sys.argv[2])))
