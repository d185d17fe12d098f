"""Fig. 6 grid study: one BEM hand-off state continued on three compressible r-z grids.

    python tools/fig06_grid_study.py [--cells 64 96 144] [--t-after 1.2e-7] [--state FILE.npz]
                                     [--out runs/fig06_grid_study] [--device cpu]
    python tools/fig06_grid_study.py --reanalyse A/study.json B/study.json

Phase 1 runs the BEM of cases/fig06_wall_pressure_link.py to its hand-off once (or loads meridian
nodes saved by an earlier run / tests/data/fig03_bem_handoff_nodes.npz with --state).  Phase 2
hands that state to each grid (sinh clustering at the axis and the wall, same stretching, so the
spacing everywhere scales as 1 / cells) and records the axis wall pressure every fluid step.
Prints, per grid: first cell size, steps, wall time, hand-off gas-volume error, jet speed after 10
steps vs the BEM's, the peak axis wall pressure and the first jet-impact peak (first local maximum
reaching half the peak, before the later ringing) with their times after the hand-off, and the
change of both between grids; writes study.json and wall_pressure.png into --out.

Current code (2026-12-14, wall-face wall map, low-Mach correction on single-phase faces only;
``--cells 43 64 96 144 --state tests/data/fig03_bem_handoff_nodes.npz``, CPU):

    cells  jet@10 vs BEM  peak p_wall(axis)
     43    -4.2%          3.79 MPa at +37.5 ns
     64    -3.4%          4.02 MPa at +33.0 ns
     96    -2.5%          4.05 MPa at +48.8 ns
    144    -1.6%          4.12 MPa at +23.3 ns

Everything below was measured BEFORE those two changes (first-cell map; the low-Mach correction then
also acted on mixed faces, where it let the bubble gas ring: tools/rayleigh_lag_study.py) and is kept
as the record of that investigation.

Measured 2026-12-14 on the shared 2-core CPU (one BEM state: t_handoff = 6.387 us, tip 74.7 m/s,
gap 1.22 um; 120 ns of fluid time; wall time includes the hand-off):

    cells  dr_min    steps  wall   jet@10 vs BEM  peak p_wall(axis)      first impact peak
     43    0.51 um    912    59 s   -4.5%         4.71 MPa at +37 ns     3.40 MPa at +24 ns
     64    0.34 um   1371   122 s   -1.4%         6.24 MPa at +46 ns     4.04 MPa at +23 ns
     96    0.23 um   2073   389 s   -1.6%         4.74 MPa at +65 ns     4.39 MPa at +26 ns
    144    0.15 um   3121   260 s   -1.4%         5.06 MPa at +48 ns     4.79 MPa at +22 ns
    216    0.10 um   1757  1872 s   -1.4%         5.39 MPa at +38 ns     4.94 MPa at +21 ns  (45 ns run)

(43 was a separate run with --state; wall times vary with the load of the shared cores.)  The
overall peak sits on the ringing after the impact and is not monotone in the grid; the first impact
peak rises monotonically (+19%, +9%, +9%, +3%).  The finest three (96/144/216) contract (0.40 then
0.15 MPa: observed order 2.5, Richardson estimate 5.02 MPa), but 64/96/144 did not (0.35 then
0.40 MPa), so the sequence is at best entering the asymptotic range: ~5.0 MPa is an indication,
not a converged value.  The paper reports 4.4 MPa.

What drives the trend (2026-12-14, ``--column`` and ``--handoff-fraction`` / ``--state``):

* hand-off time: the same BEM run handed off with the tip 5, 10 and 20 % of R_max from the far side
  (gap 1.22 / 2.55 / 5.14 um, t = 6.387 / 6.368 / 6.332 us) gives, on 43^2, first impact peaks of
  3.40 / 3.27 / 3.42 MPa, all at t = 6.411 us +- 0.5 ns, and jet speeds after 10 fluid steps within
  3.6-4.5 % of the BEM's (1.4-1.6 % on 64^2 and finer).  The hand-off moment and its velocity field
  change the peak by < 5 %, against +9..19 % per refinement: they are not the cause.
* the liquid film: at the hand-off the bubble bottom is 0.45 um above the wall, so the first cell
  next to the wall (0.51 / 0.34 / 0.23 / 0.15 / 0.10 um) spans 1.1 / 0.75 / 0.5 / 0.33 / 0.23 of the film; the
  jet's blow reaches the wall through a film that is a mixed gas-liquid cell or two.  The peak keeps
  rising while the film is resolved by more cells; this is the likely cause (not isolated by a
  separate test here).
* wall sampling: the recorded value is the first cell centre (z = dz/2) beside the axis.  At a rigid
  wall dp/dz = 0, so that sample is second order for a smooth field; ``--column`` records the next
  cells and the wall value extrapolated as p = a + b z^2 from the first two.  First impact peak,
  first cell / extrapolated: 4.04 / 3.96 MPa on 64^2, 4.79 / 4.79 MPa on 144^2: sampling accounts
  for 2 % at 64^2 and 0.1 % at 144^2, not for the trend.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def bem_handoff(case, state_file: str | None, out: Path):
    from gpucav.bem.handoff_fields import state_from_nodes

    if state_file:
        d = np.load(state_file)
        return state_from_nodes(case, d["r"], d["z"], d["phi"], float(d["t"]), float(d["R_max"])), 0.0
    from gpucav.bem.adapter import make_module

    t0 = time.perf_counter()
    bem = make_module(case)
    t = 0.0
    while bem.handoff_state() is None and bem.stop == "running" and t < case.time.t_end:
        dt = min(bem.max_dt(t), case.time.t_end - t)
        bem.step(t, dt)
        t += dt
    st = bem.handoff_state()
    if st is None:
        raise SystemExit(f"BEM stopped ({bem.stop}) at t = {bem.solver.t:.4e} s without a hand-off")
    np.savez(out / "bem_handoff_nodes.npz", r=st.r, z=st.z, phi=st.phi, t=st.t, R_max=st.R_max,
             R_eq=st.R_eq, jet_tip_velocity=st.jet_tip_velocity, p_bubble=st.p_bubble)
    return st, time.perf_counter() - t0


def axis_column_pressure(fm, n: int = 3) -> np.ndarray:
    """Mixture pressure of the first n cells above the wall in the column next to the axis [Pa]."""
    return np.array(fm.primitives()["p"][0, :n, 0], dtype=float)  # a copy: on CPU the array views device memory


def wall_extrapolated(z: np.ndarray, p: np.ndarray) -> float:
    """Wall value from the first two cell centres with dp/dz = 0 at a rigid wall: p = a + b z^2."""
    z1, z2 = z[0], z[1]
    return float((z2 * z2 * p[0] - z1 * z1 * p[1]) / (z2 * z2 - z1 * z1))


def run_grid(case, state, cells: int, t_after: float, device, column: bool = False):
    from gpucav.cases import apply_overrides
    from gpucav.fluid.adapter import FluidModule
    from gpucav.fluid.handoff import axis_jet_tip, first_impact_peak

    axes = [{"lo": 0.0, "hi": case.fluid.axes[0].hi, "cells": cells, "stretch": case.fluid.axes[0].stretch,
             "cluster_at": 0.0}] * 2
    c = apply_overrides(case, {"fluid.axes": axes}).checked()
    t0 = time.perf_counter()
    fm = FluidModule(c, device)
    fm.start_from_bem(state, state.t)
    t, t_end, steps, jet10 = state.t, state.t + t_after, 0, math.nan
    zc = fm.solver.grid.centers(1)
    cols = []
    while t < t_end * (1 - 1e-14):
        dt = min(fm.max_dt(t), t_end - t)
        fm.step(t, dt)
        t += dt
        steps += 1
        if steps == 10:
            jet10 = axis_jet_tip(fm.primitives(), fm.solver.grid, 1)[1]
        if column:
            cols.append(axis_column_pressure(fm))
    th, ph = np.asarray(fm.wall_axis_history).T
    k = int(np.argmax(ph))
    p_imp, t_imp = first_impact_peak(th - state.t, ph)
    return {"impact_peak": p_imp, "t_impact_peak": t_imp,
            "cells": cells, "dr_min": float(fm.solver.grid.min_spacing()), "steps": steps,
            "seconds": time.perf_counter() - t0, "handoff_seconds": fm.handoff_report.seconds,
            "gas_volume_error": fm.handoff_report.volume_error, "jet_speed_step10": jet10,
            "peak_wall_axis_pressure": float(ph[k]), "t_peak_after_handoff": float(th[k] - state.t),
            "peak_wall_pressure_map": float(np.max(fm.wall.maps()["peak"])),
            "t": (th - state.t).tolist(), "p": ph.tolist(), **_column_peaks(th[1:] - state.t, cols, zc)}


def _column_peaks(t, cols, zc) -> dict:
    """First-impact peaks of the second cell and of the wall value extrapolated from two cells (sampling check)."""
    if not cols:
        return {}
    from gpucav.fluid.handoff import first_impact_peak

    c = np.asarray(cols)
    pw = np.array([wall_extrapolated(zc, row) for row in c])
    out = {"z_cells": zc[:3].tolist(), "p_cell2": c[:, 1].tolist(), "p_wall_extrap": pw.tolist()}
    out["impact_peak_cell2"] = first_impact_peak(t, c[:, 1])[0]
    out["impact_peak_extrap"] = first_impact_peak(t, pw)[0]
    return out


def grid_dependence(rows: list[dict]) -> None:
    """Change of each peak measure between successive grids, and a Richardson estimate where it applies."""
    for key in ("peak_wall_axis_pressure", "impact_peak"):
        for r0, r1 in zip(rows, rows[1:]):
            print(f"{key}: {r0['cells']} -> {r1['cells']}: {100 * (r1[key] / r0[key] - 1):+.1f}%")
        if len(rows) >= 3:
            p1, p2, p3 = (r[key] for r in rows[-3:])
            ratio = rows[-2]["cells"] / rows[-3]["cells"]
            if (p2 - p1) * (p3 - p2) > 0 and abs(p3 - p2) < abs(p2 - p1):
                order = math.log(abs(p2 - p1) / abs(p3 - p2)) / math.log(ratio)
                print(f"{key}: observed order {order:.2f} (ratio ~{ratio:.2f}); "
                      f"Richardson estimate {(p3 + (p3 - p2) / (ratio ** order - 1)) / 1e6:.3f} MPa")
            else:
                print(f"{key}: not in the asymptotic range (non-monotone or non-contracting): no Richardson estimate")


def reanalyse(paths: list[str]) -> int:
    """Grid dependence from the study.json files of earlier runs (grids merged, sorted by cells)."""
    from gpucav.fluid.handoff import first_impact_peak

    rows = []
    for p in paths:
        rows += json.loads(Path(p).read_text())["grids"]
    rows.sort(key=lambda r: r["cells"])
    for r in rows:
        t, p = np.asarray(r["t"]), np.asarray(r["p"])
        r["impact_peak"], r["t_impact_peak"] = first_impact_peak(t, p)
        print(f"cells {r['cells']:4d}  dr_min {r['dr_min'] * 1e6:.3f} um  steps {r['steps']:5d}  {r['seconds']:6.1f} s  "
              f"peak {r['peak_wall_axis_pressure'] / 1e6:.3f} MPa at +{r['t_peak_after_handoff'] * 1e9:.1f} ns; "
              f"first impact peak {r['impact_peak'] / 1e6:.3f} MPa at +{r['t_impact_peak'] * 1e9:.1f} ns")
    grid_dependence(rows)
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, nargs="+", default=[64, 96, 144])
    ap.add_argument("--t-after", type=float, default=None, help="fluid time after the hand-off [s]")
    ap.add_argument("--state", default=None, help="saved BEM hand-off nodes (.npz) instead of running the BEM")
    ap.add_argument("--out", default="runs/fig06_grid_study")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--handoff-fraction", type=float, default=None,
                    help="BEM hand-off when the jet tip is this fraction of R_max from the far side (default: the case's)")
    ap.add_argument("--wall-pressure", choices=("face", "cell"), default=None,
                    help="wall map sampling (fluid.probes.wall_pressure; default: the case's)")
    ap.add_argument("--column", action="store_true",
                    help="also record the first cells of the axis column every step (wall-sampling check)")
    ap.add_argument("--reanalyse", nargs="+", default=None, metavar="STUDY_JSON",
                    help="only print the grid dependence of earlier runs' study.json files")
    a = ap.parse_args(argv)
    if a.reanalyse:
        return reanalyse(a.reanalyse)
    from gpucav.cases import load_module
    from gpucav.device import select

    mod = load_module("fig06_wall_pressure_link")
    over = {} if a.handoff_fraction is None else {"bem.handoff_fraction": a.handoff_fraction}
    if a.wall_pressure is not None:
        over["fluid.probes.wall_pressure"] = a.wall_pressure
    case = mod.make_case(**over).checked()
    t_after = a.t_after or mod.T_AFTER
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    device = select(a.device)
    state, bem_s = bem_handoff(case, a.state, out)
    print(f"BEM hand-off: t = {state['t']:.5e} s, R_eq = {state['R_eq'] * 1e6:.3f} um, jet tip "
          f"{state['jet_tip_velocity']:.2f} m/s, gap {state['jet_gap'] * 1e6:.3f} um, p_bubble "
          f"{state['p_bubble'] / 1e6:.4f} MPa, bubble bottom {min(state['z']) * 1e6:.3f} um above the wall "
          f"({bem_s:.0f} s{' , from ' + a.state if a.state else ''})")
    rows = []
    for n in a.cells:
        r = run_grid(case, state, n, t_after, device, column=a.column)
        rows.append(r)
        print(f"cells {n:4d}  dr_min {r['dr_min'] * 1e6:.3f} um  steps {r['steps']:5d}  {r['seconds']:6.1f} s  "
              f"gas vol err {100 * r['gas_volume_error']:+.3f}%  jet@10 {r['jet_speed_step10']:.2f} m/s "
              f"({100 * (r['jet_speed_step10'] / state['jet_tip_velocity'] - 1):+.2f}% vs BEM)  "
              f"peak p_wall(axis) {r['peak_wall_axis_pressure'] / 1e6:.3f} MPa at "
              f"+{r['t_peak_after_handoff'] * 1e9:.1f} ns; first impact peak {r['impact_peak'] / 1e6:.3f} MPa at "
              f"+{r['t_impact_peak'] * 1e9:.1f} ns", flush=True)
        if "impact_peak_extrap" in r:
            print(f"    sampling: first impact peak at the 2nd cell {r['impact_peak_cell2'] / 1e6:.3f} MPa, "
                  f"extrapolated to the wall {r['impact_peak_extrap'] / 1e6:.3f} MPa", flush=True)
    grid_dependence(rows)
    summary = {"t_handoff": state.t, "bem_jet_tip_velocity": state.jet_tip_velocity, "t_after": t_after,
               "bem_seconds": bem_s, "paper_peak": 4.4e6, "grids": rows}
    (out / "study.json").write_text(json.dumps(summary, indent=1))
    try:
        from gpucav.io.plots import figure, save_figure

        fig, ax = figure()
        for r in rows:
            ax.plot(np.asarray(r["t"]) * 1e9, np.asarray(r["p"]) / 1e6, label=f"{r['cells']}^2 cells")
        ax.axhline(4.4, ls="--", c="k", lw=0.8, label="paper peak 4.4 MPa")
        ax.set_xlabel("t - t_handoff [ns]"), ax.set_ylabel("wall pressure on the axis [MPa]"), ax.legend()
        save_figure(fig, out / "wall_pressure.png")
    except Exception as e:  # plotting is optional for the numbers
        print(f"(no plot: {e})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
