"""The wall jet's front and steadiness from a fig08 / fig09 run's series.h5 (the wall-shear probes).

For each wall probe (case.json's fluid.probes.points, distance r from the orifice centre): the front's arrival,
the first sample where |tau_w| exceeds ``--fraction`` (0.3) of its mean over the last window (NaN, "not
reached", where that mean is below 5 % of the largest probe's), and the mean wall
shear over consecutive windows of ``--window`` D/V0 (5) from ``--start`` (25) on, so that one sees where the
mean has stopped moving.  Times in D/V0 (D and V0 from summary.json's jet_D / jet_V0).  Prints a table and
with --json writes it.  Used for the README's 3D c = 500 numbers:
    python tools/jet_wall_front.py runs/fig08_3d_c500

The summary's steadiness check on the wall shear as well: the mean over the two halves of the run's averaging
window (the first sample at or after probes.average_after to the last sample, split at its midpoint as the
fluid module splits the mean velocity; summary.json's jet_mean_split_t where the run has it), their change
(second - first) / the whole window's mean, and "settled" where |change| <= gpucav.fluid.jetstats.SETTLED_TOL
(5 %) on a probe the front has reached.  The summary tests u_m of the mean velocity profiles, this the wall
shear under them: a second look, not the same number.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import h5py
import numpy as np

from gpucav.fluid.jetstats import SETTLED_TOL


def front_table(run: Path, fraction: float = 0.3, window: float = 5.0, start: float = 25.0) -> dict:
    summary = json.loads((run / "summary.json").read_text())
    D, V0 = summary["jet_D"]["value"], summary["jet_V0"]["value"]
    case = json.loads((run / "case.json").read_text())["case"]
    pts = case["fluid"]["probes"]["points"]
    with h5py.File(run / "series.h5", "r") as f:
        t = f["t"][()] * V0 / D
        taus = [f[f"fluid_tau_wall_probe{i}"][()] for i in range(len(pts))]
    # r from the orifice centre: the nozzle's centre in the wall plane (probes lie in that plane)
    centre = case["fluid"]["boundaries"].get("nozzle", {}).get("center", [0.0, 0.0])
    rows = []
    floor = 0.05 * max(abs(float(np.mean(tau[t >= t[-1] - window + 1e-9]))) for tau in taus)
    after = case["fluid"]["probes"].get("average_after")
    avg = t >= (math.inf if after is None else after * V0 / D) - 1e-9
    split = summary.get("jet_mean_split_t", {}).get("value")
    if avg.any():
        split = 0.5 * (t[avg][0] + t[-1]) if split is None else split * V0 / D
        h2 = avg & (t >= split - 1e-9)
        h1 = avg & ~h2
    halves = bool(avg.any()) and h1.any() and h2.any()
    edges = np.arange(start, t[-1] + 1e-9, window)
    last = t >= t[-1] - window + 1e-9
    for p, tau in zip(pts, taus):
        lateral = p[:-1] if len(p) == 3 else p[:1]
        r = math.hypot(*(float(a) - float(c) for a, c in zip(lateral, list(centre) + [0.0]))) / D
        m_last = float(np.mean(tau[last]))
        # a probe whose last-window mean is below 5 % of the largest probe's: the front has not reached it
        hit = np.where(np.abs(tau) > fraction * abs(m_last))[0] if abs(m_last) >= floor else np.array([], int)
        means = [float(np.mean(tau[(t >= a) & (t < a + window)])) for a in edges[:-1]]
        change, settled = math.nan, False
        if halves:
            m1, m2, m_all = (float(np.mean(tau[sel])) for sel in (h1, h2, avg))
            change = (m2 - m1) / abs(m_all) if m_all != 0.0 else math.nan
            settled = bool(hit.size and abs(change) <= SETTLED_TOL)
        rows.append({"r_over_D": r, "arrival": float(t[hit[0]]) if hit.size else math.nan,
                     "window_means_Pa": means, "half_change": change, "settled": settled})
    return {"windows": [[float(a), float(a + window)] for a in edges[:-1]], "probes": rows,
            "fraction": fraction, "halves": ([float(t[avg][0]), float(split), float(t[-1])] if halves else None),
            "settled_tol": SETTLED_TOL}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--fraction", type=float, default=0.3)
    ap.add_argument("--window", type=float, default=5.0)
    ap.add_argument("--start", type=float, default=25.0)
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    tab = front_table(a.run, a.fraction, a.window, a.start)
    hv = tab["halves"]
    head = (f"   halves {hv[0]:g}-{hv[1]:g} / {hv[1]:g}-{hv[2]:g}: change, settled (<= {tab['settled_tol']:.0%})"
            if hv else "   (no averaging window with two halves)")
    print("r/D  arrival[D/V0]  mean |tau_w| [kPa] over " + " ".join(f"{w0:g}-{w1:g}" for w0, w1 in tab["windows"]) + head)
    for row in tab["probes"]:
        tail = f"   {100 * row['half_change']:+6.1f} %  {'yes' if row['settled'] else 'no'}" if hv else ""
        print(f"{row['r_over_D']:4.1f}  {row['arrival']:12.1f}   "
              + " ".join(f"{m / 1e3:7.2f}" for m in row["window_means_Pa"]) + tail)
    if a.json:
        a.json.write_text(json.dumps(tab, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
