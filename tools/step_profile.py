"""Where a case's time step goes on the host: launches per step by kernel, wall time per step, and a cProfile
of the step loop (the same loop as Simulation.advance without output events).

    python tools/step_profile.py CASE [--param k=v ...] [--set a.b=v ...] [--device cuda] [--steps 200]

Three passes after one untimed step (kernel loads): plain steps timed with a device synchronize at both ends
(wall ms per step), the same number of steps counting wp.launch calls by kernel, then a cProfile pass (its
times carry the profiler's own overhead, roughly 2x on Python-heavy code: read them as shares, not absolute
times). On CUDA the launches are asynchronous, so host time that overlaps device work is hidden in the plain
pass and shows up only where the host waits (array reads such as .numpy(), synchronize).
"""
from __future__ import annotations

import argparse
import collections
import cProfile
import io
import json
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import warp as wp  # noqa: E402

from gpucav import cases  # noqa: E402
from gpucav.device import select  # noqa: E402
from gpucav.simulation import build_simulation  # noqa: E402


def _parse_params(items: list[str]) -> dict:
    out = {}
    for it in items:
        k, sep, v = it.partition("=")
        if not sep:
            raise SystemExit(f"--param {it!r}: expected name=value")
        try:
            out[k] = json.loads(v)
        except json.JSONDecodeError:
            out[k] = v
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("--param", action="append", default=[], help="name=value of make_case")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="a.b=value case override")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--top", type=int, default=30)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    if a.steps < 1:
        raise SystemExit("--steps: must be >= 1")
    sets = ["output.samples=2", "output.plots=false", "output.checkpoints=0", "output.vtk_frames=0"] + a.sets
    case = cases.build(a.case, cases.parse_sets(sets), _parse_params(a.param))
    device = select(a.device)
    sim = build_simulation(case, device)

    def step():
        live = sim.active()
        dt = min([sim.case.time.dt_max] + [m.max_dt(sim.t) for m in live])
        sim._step(live, dt)
        sim.t += dt
        sim.step_count += 1

    step()
    wp.synchronize()
    t0 = time.perf_counter()
    for _ in range(a.steps):
        step()
    wp.synchronize()
    wall_ms = (time.perf_counter() - t0) / a.steps * 1e3

    counts: collections.Counter = collections.Counter()
    launch = wp.launch

    def counting(kernel, *args, **kw):
        counts[getattr(kernel, "key", str(kernel))] += 1
        return launch(kernel, *args, **kw)

    wp.launch = counting
    try:
        for _ in range(a.steps):
            step()
    finally:
        wp.launch = launch
    wp.synchronize()

    prof = cProfile.Profile()
    prof.enable()
    for _ in range(a.steps):
        step()
    wp.synchronize()
    prof.disable()
    buf = io.StringIO()
    st = pstats.Stats(prof, stream=buf)
    st.sort_stats("tottime").print_stats(a.top)
    st.sort_stats("cumulative").print_stats(r"gpucav", a.top)

    per_step = {k: v / a.steps for k, v in counts.most_common()}
    print(f"{a.case} params {a.param} sets {a.sets} on {device.name} ({device.warp}): {a.steps} steps, "
          f"{sim.step_count} in all, t = {sim.t:.6e} s")
    print(f"wall per step {wall_ms:.3f} ms; launches per step {sum(per_step.values()):.1f}")
    for k, v in per_step.items():
        print(f"  {v:7.2f}  {k}")
    print(buf.getvalue())
    if a.json:
        Path(a.json).write_text(json.dumps({"case": a.case, "params": a.param, "sets": a.sets, "device": device.name,
                                            "steps": a.steps, "wall_ms_per_step": wall_ms,
                                            "launches_per_step": per_step}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
