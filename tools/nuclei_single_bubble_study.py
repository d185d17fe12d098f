"""The issue-11 study of ``nuclei_single_bubble``: the Fig. 2 bubble as one two-way nucleus against the
Keller-Herring ODE for sigma / dx in {0.5, 1, 1.5} and dx / R_max in {1, 2, 4}, with and without the
self-influence correction.

    python tools/nuclei_single_bubble_study.py [--jobs 2] [--out FILE.json] [--points "w,d;w,d"] [--set k=v ...]

Prints R_max_error, t_min_error, R_min_error per point (bounds 3 % / 3 % / 5 %) and writes them as JSON.
CPU, float64, the case's defaults otherwise (12^3 octant, SSP-RK2, time.cfl = 0.3).
"""
from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor

WIDTHS = (0.5, 1.0, 1.5)
DX = (1.0, 2.0, 4.0)
KEYS = ("R_max_error", "t_min_error", "R_min_error")


def run_point(width: float, dx: float, correction: bool, sets: dict[str, str]) -> dict:
    from gpucav import cases  # noqa: PLC0415  (each worker process imports on its own)
    from gpucav.device import select  # noqa: PLC0415
    from gpucav.simulation import build_simulation  # noqa: PLC0415

    s = {"nuclei.kernel_width": str(width), "nuclei.self_correction": str(correction).lower(), **sets}
    case = cases.build("nuclei_single_bubble", s, {"dx_over_Rmax": str(dx)})
    t0 = time.time()
    sim = build_simulation(case, select("cpu"))
    row = {"kernel_width": width, "dx_over_Rmax": dx, "self_correction": correction}
    try:
        sim.advance()
        summ = {k: v[0] for k, v in sim.summary().items()}
        row.update({k: summ.get(k) for k in KEYS + ("liquid_mass_error", "steps")})
    except Exception as e:  # noqa: BLE001  (a failed point is a result of the study)
        row["error"] = f"{type(e).__name__}: {e}"
    row["seconds"] = round(time.time() - t0, 1)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="nuclei_single_bubble_study.json")
    ap.add_argument("--points", default="", help="'width,dx;width,dx' (default: the 3 x 3 matrix)")
    ap.add_argument("--no-uncorrected", action="store_true", help="skip the runs without the correction")
    ap.add_argument("--set", action="append", default=[], help="extra case override key=value")
    a = ap.parse_args()
    pts = ([tuple(float(v) for v in p.split(",")) for p in a.points.split(";")] if a.points
           else [(w, d) for d in DX for w in WIDTHS])
    sets = dict(s.split("=", 1) for s in a.set)
    jobs = [(w, d, True) for w, d in pts] + ([] if a.no_uncorrected else [(w, d, False) for w, d in pts])
    with ProcessPoolExecutor(max_workers=a.jobs) as ex:
        rows = list(ex.map(run_point, *zip(*jobs), [sets] * len(jobs)))
    print(f"{'sigma/dx':>8} {'dx/Rmax':>7} {'corr':>5} {'R_max':>8} {'t_min':>8} {'R_min':>8} {'steps':>6} {'s':>6}")
    for r in rows:
        if "error" in r:
            print(f"{r['kernel_width']:8.1f} {r['dx_over_Rmax']:7.1f} {str(r['self_correction']):>5}  {r['error']}")
            continue
        e = [100 * r[k] if r[k] is not None else float("nan") for k in KEYS]
        print(f"{r['kernel_width']:8.1f} {r['dx_over_Rmax']:7.1f} {str(r['self_correction']):>5} "
              f"{e[0]:+7.2f}% {e[1]:+7.2f}% {e[2]:+7.2f}% {r['steps']:6.0f} {r['seconds']:6.0f}")
    with open(a.out, "w") as f:
        json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
