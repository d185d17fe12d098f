"""Where a case's time step goes on the host: launches per step by kernel, wall time per step, and a cProfile
of the step loop (the same loop as Simulation.advance without output events).

    python tools/step_profile.py CASE [--param k=v ...] [--set a.b=v ...] [--device cuda] [--steps 200]
                                 [--recorded env|on|off|ab] [--rounds 3]

``--recorded ab`` builds the case twice in this process, with the recorded launches off and on
(GPUCAV_RECORDED_LAUNCHES), times both in turns (``--rounds`` each) and prints the best on / off ratio; the launch
counts and the profile are then of the "on" build.

Three passes after one untimed step (kernel loads): plain steps timed with a device synchronize at both ends
(wall ms per step), the same number of steps counting launches by kernel (wp.launch calls and the replays of
kernels/launch.py's recorded launches), then a cProfile pass (its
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
import os
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import warp as wp  # noqa: E402

from gpucav import cases  # noqa: E402
from gpucav.device import select  # noqa: E402
from gpucav.kernels.launch import RECORDED_LAUNCHES_ENV  # noqa: E402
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
    ap.add_argument("--recorded", choices=("env", "on", "off", "ab"), default="env",
                    help="recorded launches (kernels/launch.py LaunchCache) on / off, or ab: both builds timed in turns")
    ap.add_argument("--rounds", type=int, default=3, help="--recorded ab: timed rounds of each")
    a = ap.parse_args(argv)
    if a.steps < 1:
        raise SystemExit("--steps: must be >= 1")
    sets = ["output.samples=2", "output.plots=false", "output.checkpoints=0", "output.vtk_frames=0"] + a.sets
    case = cases.build(a.case, cases.parse_sets(sets), _parse_params(a.param))
    device = select(a.device)

    def build(recorded: str):
        """(sim, step) with the recorded launches on / off ("env": as GPUCAV_RECORDED_LAUNCHES says); one
        untimed step (kernel loads, first recordings)."""
        if recorded != "env":
            os.environ[RECORDED_LAUNCHES_ENV] = "1" if recorded == "on" else "0"
        sim = build_simulation(case, device)

        def step():
            live = sim.active()
            dt = min([sim.case.time.dt_max] + [m.max_dt(sim.t) for m in live])
            sim._step(live, dt)
            sim.t += dt
            sim.step_count += 1

        step()
        wp.synchronize()
        return sim, step

    def timed(step) -> float:
        t0 = time.perf_counter()
        for _ in range(a.steps):
            step()
        wp.synchronize()
        return (time.perf_counter() - t0) / a.steps * 1e3

    ab = {}
    if a.recorded == "ab":  # both builds in this process, timed in turns (off, on) x rounds: the ratio on / off
        runs = {r: build(r) for r in ("off", "on")}
        for _ in range(a.rounds):
            for r in ("off", "on"):
                ab.setdefault(r, []).append(timed(runs[r][1]))
        sim, step = runs["on"]
        wall_ms = min(ab["on"])
    else:
        sim, step = build(a.recorded)
        wall_ms = timed(step)

    counts: collections.Counter = collections.Counter()
    launch, replay = wp.launch, wp.Launch.launch

    def counting(kernel, *args, **kw):  # a recording (record_cmd) launches nothing: its replay is counted below
        if not kw.get("record_cmd"):
            counts[getattr(kernel, "key", str(kernel))] += 1
        return launch(kernel, *args, **kw)

    def counting_replay(cmd, *args, **kw):  # kernels/launch.py LaunchCache's recorded launches
        counts[getattr(cmd.kernel, "key", str(cmd.kernel))] += 1
        return replay(cmd, *args, **kw)

    wp.launch, wp.Launch.launch = counting, counting_replay
    try:
        for _ in range(a.steps):
            step()
    finally:
        wp.launch, wp.Launch.launch = launch, replay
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
    print(f"wall per step {wall_ms:.3f} ms; launches per step {sum(per_step.values()):.1f}; recorded launches "
          f"{a.recorded} ({RECORDED_LAUNCHES_ENV}={os.environ.get(RECORDED_LAUNCHES_ENV, '(unset: on)')})")
    if ab:
        on, off = min(ab["on"]), min(ab["off"])
        print(f"A/B recorded launches, {a.rounds} rounds of {a.steps} steps each: off {' '.join(f'{v:.3f}' for v in ab['off'])}"
              f" ms, on {' '.join(f'{v:.3f}' for v in ab['on'])} ms; best on / off = {on:.3f} / {off:.3f} = {on / off:.3f}")
    for k, v in per_step.items():
        print(f"  {v:7.2f}  {k}")
    print(buf.getvalue())
    if a.json:
        Path(a.json).write_text(json.dumps({"case": a.case, "params": a.param, "sets": a.sets, "device": device.name,
                                            "steps": a.steps, "wall_ms_per_step": wall_ms,
                                            "launches_per_step": per_step, "recorded": a.recorded,
                                            "ab_ms_per_step": ab}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
