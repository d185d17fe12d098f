#!/usr/bin/env python3
"""Figs. 32-35 study: one BEM phase, then the coupled fluid + VS coating run for several layer thicknesses.

    python tools/fig32_35_study.py OUT [--thickness 100e-6,50e-6,25e-6] [--param k=v ...] [--set a.b=v ...]
                                       [--samples 60000] [--device cpu|cuda] [--synthetic] [--stage bem|coupled|all]

Why a tool: the BEM phase of cases/fig32_35_coupled.py (growth and collapse of the Fig. 31 bubble, ~2.7 ms,
~1500 BEM steps, ~10 min of one CPU core) does not depend on the coating, and the coating does not step
before the hand-off (it waits with the fluid), so every thickness shares it.  And the loop's samples are
spaced evenly over [0, t_end]: 400 of them put about one sample in the 6 us after the hand-off, while
Fig. 34 needs the pit-depth history there; denser samples from t = 0 would cap the BEM step.

1. ``OUT/bem``: the case with no fluid and no coating, the BEM stopped ``--margin`` (5 us) before the
   expected hand-off (cases/fig32_35_coupled.py T_HANDOFF_EXPECTED; the tool refuses a BEM that handed
   off already).
2. For each thickness: a seed checkpoint ``OUT/seed_<h>.h5`` = the BEM state, time and series of step 1 plus
   the fluid and coating of a freshly built coupled case (both still at their initial state, exactly what
   a direct run holds before the hand-off), with the output events moved past the seed time; then
   ``gpucav run fig32_35_coupled --param thickness=<h> --set output.samples=<samples> --restart seed`` into
   ``OUT/h<h>um`` (the normal runner: summary, series, plots, VTK, the hand-off in the loop).
3. ``--synthetic``: cases/fig34_vs_coating_pit.py at the same thicknesses into ``OUT/synthetic_h<h>um``.
4. ``OUT/fig34_35.png``: pit depth vs time after the hand-off and the final pit profiles, coupled beside
   synthetic (gpucav/report.py fig34_35_figure).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from gpucav import cases
from gpucav.device import select
from gpucav.io import h5
from gpucav.report import fig34_35_figure
from gpucav.runner import run_case
from gpucav.simulation import Events, build_simulation

CASE = "fig32_35_coupled"


def _um(h: float) -> str:
    return f"{h * 1e6:g}"


def bem_stage(out: Path, params: dict[str, str], margin: float, device) -> Path:
    """Run the BEM alone to T_HANDOFF_EXPECTED - margin; returns its final checkpoint."""
    mod = cases.load_module(CASE)
    case = cases.build(CASE, {}, params)
    t_stop = mod.T_HANDOFF_EXPECTED - margin
    bem_case = dataclasses.replace(case, name=CASE, fluid=None, coating=None,
                                   bem=dataclasses.replace(case.bem, handoff_to_fluid=False),
                                   time=dataclasses.replace(case.time, t_end=t_stop),
                                   output=dataclasses.replace(case.output, vtk_frames=0, checkpoints=0))
    final = out / "bem" / "checkpoints" / "final.h5"
    if final.is_file():
        print(f"bem stage: reusing {final}")
        return final
    res = run_case(bem_case.checked(), out / "bem", device)
    t_h = res.summary.get("bem_t_handoff", {}).get("value")
    if t_h is not None:
        raise SystemExit(f"bem stage: the BEM handed off at {t_h:.6e} s, before the stop at {t_stop:.6e} s; "
                         f"lower T_HANDOFF_EXPECTED in cases/{CASE}.py or raise --margin")
    return final


def seed(bem_ckpt: Path, case, device, path: Path) -> None:
    """Seed checkpoint for ``case``: the BEM phase of ``bem_ckpt`` with this case's fluid and coating at rest."""
    state, _ = h5.read_checkpoint(bem_ckpt)
    sim = build_simulation(case, device)
    fresh = sim.state_dict()
    out = {k: v for k, v in fresh.items() if k.split("/")[0] in ("fluid", "coating")}
    out.update({k: v for k, v in state.items() if k.startswith(("bem/", "series/"))})
    # a direct run samples the waiting coating at rest during the BEM phase (the fluid: not at all, NaN)
    n = len(state["series/t"])
    for k, v in sim.coating.sample(0.0).items():
        out[f"series/{k}"] = np.full(n, float(v))
    t = float(state["sim/t"])
    o = case.output
    ev = Events(case.time.t_end, o.samples, o.vtk_frames, o.checkpoints)
    tol = 1e-12 * case.time.t_end
    nxt = [next((k for k in range(n) if ev.time_of(kind, k) > t + tol), n) for kind, n in
           (("sample", o.samples), ("vtk", o.vtk_frames))]
    nck = next((k for k in range(1, o.checkpoints + 1) if ev.time_of("checkpoint", k) > t + tol), o.checkpoints + 1)
    out.update({"sim/t": np.array(t), "sim/step": state["sim/step"], "sim/handoff_time": np.array(np.nan),
                "sim/events": np.array([nxt[0], nxt[1], nck])})
    h5.write_checkpoint(path, out, case.to_dict())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--thickness", default="100e-6,50e-6,25e-6")
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                    help="more fig32_35_coupled parameters (cells, t_after, nodes, coating_cell, width)")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="A.B=VALUE",
                    help="more case overrides of the coupled runs, e.g. output.vtk_frames=0 where pyvista is missing")
    ap.add_argument("--samples", type=int, default=60000, help="output.samples of the coupled runs")
    ap.add_argument("--margin", type=float, default=5e-6, help="stop the BEM stage this long before the hand-off")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--synthetic", action="store_true", help="also run fig34_vs_coating_pit at each thickness")
    ap.add_argument("--stage", choices=("bem", "coupled", "all"), default="all")
    a = ap.parse_args(argv)
    device = select(a.device)
    params = cases.parse_sets(a.param)
    a.out.mkdir(parents=True, exist_ok=True)
    ckpt = bem_stage(a.out, params, a.margin, device)
    if a.stage == "bem":
        return 0
    runs, synth = [], []
    for h in (float(x) for x in a.thickness.split(",")):
        p = {**params, "thickness": repr(h)}
        sets = {**cases.parse_sets(a.sets), "output.samples": str(a.samples)}
        case = cases.build(CASE, sets, p)
        path = a.out / f"seed_h{_um(h)}um.h5"
        seed(ckpt, case, device, path)
        run_dir = a.out / f"h{_um(h)}um"
        if not (run_dir / "summary.json").is_file():
            cmd = [sys.executable, "-m", "gpucav.cli", "run", CASE, "--device", a.device, "--out", str(run_dir),
                   "--restart", str(path)] + [f"--param={k}={v}" for k, v in p.items()] + \
                  [f"--set={k}={v}" for k, v in sets.items()]
            print(" ".join(cmd), flush=True)
            subprocess.run(cmd, check=False)
        runs.append((h, run_dir))
        if a.synthetic:
            sdir = a.out / f"synthetic_h{_um(h)}um"
            if not (sdir / "summary.json").is_file():
                run_case(cases.build("fig34_vs_coating_pit", {"coating.thickness": repr(h)}, {}), sdir, device)
            synth.append((h, sdir))
    png = fig34_35_figure(a.out / "fig34_35.png", runs, synth)
    print(json.dumps({"figure": str(png), "runs": [str(r) for _h, r in runs]}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
