"""Per-step phase times and host traffic of the coupled nuclei step (the bench's set-up, gpucav/benches/nuclei.py).

Runs ``bench_case(n, count)`` as the bench does (lead-in steps untimed), then ``steps`` coupled steps with each
phase timed (wp.synchronize around it) and every kernel launch timed apart; counts per step the device->host
reads (wp.array.numpy and their bytes), the allocations (wp.zeros/wp.empty and bytes), wp.copy and host->device
assigns.  Each launch is followed by wp.synchronize, so the launch times are kernel times (plus, on CUDA, a
launch latency each); the phase times are what the phase costs with those syncs.

    python tools/nuclei_overhead_profile.py --n 96 --count 1000 --steps 3 [--device cuda] [--json out.json]
        [--full-kernels]   (source and max_dt on every cell: NucleiSolver.near_kernels off, the A/B baseline)
        [--ab 20]          (then, on the last state, the source hook and max_dt with the full-grid and the near
                            kernels, interleaved 20 times each, timed with a synchronize around each call, and
                            whether the two give the same rhs / maxima bit for bit: "ab" in the output)
"""
from __future__ import annotations

import argparse
import collections
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import warp as wp  # noqa: E402

from gpucav.benches.nuclei import advance_coupled, bench_case  # noqa: E402
from gpucav.fluid.adapter import make_module as make_fluid  # noqa: E402
from gpucav.nuclei.adapter import make_module as make_nuclei  # noqa: E402


class Meter:
    """Counts and times host traffic and launches while ``on``."""

    def __init__(self):
        self.on = False
        self.c = collections.Counter()
        self.launch_s = collections.Counter()
        self.launch_n = collections.Counter()
        self.sort_s = 0.0
        self._install()

    def _install(self):
        m = self
        numpy0, zeros0, empty0, copy0, launch0, assign0 = (wp.array.numpy, wp.zeros, wp.empty, wp.copy, wp.launch,
                                                            wp.array.assign)
        zero0 = wp.array.zero_
        sort0 = wp.utils.radix_sort_pairs

        def numpy(self):
            out = numpy0(self)
            if m.on:
                m.c["numpy_calls"] += 1
                m.c["numpy_bytes"] += out.nbytes
            return out

        def counted_alloc(alloc0):
            def alloc(*a, **k):
                out = alloc0(*a, **k)
                if m.on:
                    m.c["alloc_calls"] += 1
                    m.c["alloc_bytes"] += out.capacity
                return out
            return alloc

        zeros, empty = counted_alloc(zeros0), counted_alloc(empty0)

        def copy(dst, src, *a, **k):
            if m.on:
                m.c["copy_calls"] += 1
            return copy0(dst, src, *a, **k)

        def assign(self, src):
            if m.on:
                m.c["assign_calls"] += 1
                m.c["assign_bytes"] += np.asarray(src).nbytes if not isinstance(src, wp.array) else 0
            return assign0(self, src)

        def zero_(self):
            if m.on:
                m.c["zero_calls"] += 1
                m.c["zero_bytes"] += self.capacity
            return zero0(self)

        def launch(kernel, *a, **k):
            if not m.on:
                return launch0(kernel, *a, **k)
            t0 = time.perf_counter()
            out = launch0(kernel, *a, **k)
            wp.synchronize()
            key = kernel.key
            m.launch_s[key] += time.perf_counter() - t0
            m.launch_n[key] += 1
            return out

        def sort(*a, **k):
            t0 = time.perf_counter()
            out = sort0(*a, **k)
            wp.synchronize()
            if m.on:
                m.sort_s += time.perf_counter() - t0
            return out

        wp.array.numpy, wp.zeros, wp.empty, wp.copy, wp.launch, wp.array.assign = numpy, zeros, empty, copy, launch, assign
        wp.array.zero_ = zero_
        wp.utils.radix_sort_pairs = sort


def ab_kernels(fl, nu, t: float, reps: int) -> dict:
    """The source hook (one stage's call, on a copy of the fluid's rhs) with NucleiSolver.near_kernels off and on,
    interleaved, and max_dt beside it (its kernel is the same either way since the near step-rate variant went):
    mean ms per call and whether both sources give the same bytes."""
    s, v = nu.solver, nu.view
    q, base = fl.state.q, wp.clone(fl.solver.rhs)
    rhs = {on: wp.empty_like(base) for on in (False, True)}
    ms = collections.Counter()
    was = s.near_kernels
    for _ in range(reps):
        for on in (False, True):
            s.near_kernels = on
            wp.copy(rhs[on], base)
            wp.synchronize()
            t0 = time.perf_counter()
            s.source(v, q, v.w, t, rhs[on])
            wp.synchronize()
            t1 = time.perf_counter()
            s.max_dt()  # (includes the read of its three maxima)
            t2 = time.perf_counter()
            ms[f"source_{'near' if on else 'full'}"] += 1e3 * (t1 - t0) / reps
            ms["max_dt"] += 1e3 * (t2 - t1) / (2 * reps)
    s.near_kernels = was
    mask = s._near[0].numpy() if s._near is not None else np.zeros(1)
    return {"ms": dict(ms), "source_bitwise": rhs[False].numpy().tobytes() == rhs[True].numpy().tobytes(),
            "near_cell_fraction": float(mask.mean()), "field_clean": bool(s._field_clean)}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=96)
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=3)
    ap.add_argument("--lead", type=int, default=2)
    ap.add_argument("--device", default="cpu", help="cpu or cuda (each launch is timed with a synchronize after it)")
    ap.add_argument("--json", default="")
    ap.add_argument("--ab", type=int, default=0, help="repetitions of the full vs near source / max_dt A/B")
    ap.add_argument("--full-kernels", action="store_true",
                    help="NucleiSolver.near_kernels = False: the full-grid source and step-rate kernels")
    a = ap.parse_args(argv)
    meter = Meter()
    wp.init()
    case = bench_case(a.n, a.count)
    fl = make_fluid(case, a.device)
    nu = make_nuclei(case, a.device)
    nu.couple(fl)
    nu.solver.near_kernels = not a.full_kernels
    t = 0.0
    for _ in range(a.lead):  # compiles
        t += advance_coupled(fl, nu, t)
    phases = collections.Counter()
    meter.on = True

    def timed(name, fn, *args):
        wp.synchronize()
        t0 = time.perf_counter()
        out = fn(*args)
        wp.synchronize()
        phases[name] += time.perf_counter() - t0
        return out

    for _ in range(a.steps):
        lim = timed("nuclei.max_dt", nu.max_dt, t)
        dt = min(timed("fluid.max_dt", fl.max_dt, t), lim)
        timed("fluid.step (with source hook)", fl.step, t, dt)
        timed("nuclei.sample_fluid", nu.sample_fluid, fl)
        timed("nuclei.step", nu.step, t, dt)
        timed("nuclei.deposit", nu.deposit, fl)
        t += dt
    meter.on = False
    S = a.steps
    out = {"device": a.device, "n": a.n, "cells": a.n ** 3, "count": a.count, "steps": S,
           "near_kernels": nu.solver.near_kernels,
           "phase_ms": {k: 1e3 * v / S for k, v in phases.items()},
           "launch_ms": {k: 1e3 * v / S for k, v in sorted(meter.launch_s.items(), key=lambda kv: -kv[1])},
           "launches_per_step": {k: v / S for k, v in meter.launch_n.items()},
           "radix_sort_ms": 1e3 * meter.sort_s / S,
           "host_per_step": {k: v / S for k, v in meter.c.items()}}
    if a.ab:
        out["ab"] = ab_kernels(fl, nu, t, a.ab)
    txt = json.dumps(out, indent=1)
    print(txt)
    if a.json:
        Path(a.json).write_text(txt)


if __name__ == "__main__":
    main()
