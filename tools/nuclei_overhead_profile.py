"""Per-step phase times and host traffic of the coupled nuclei step (the bench's set-up, gpucav/benches/nuclei.py).

Runs ``bench_case(n, count)`` as the bench does (lead-in steps untimed), then ``steps`` coupled steps with each
phase timed (wp.synchronize around it) and every kernel launch timed apart; counts per step the device->host
reads (wp.array.numpy and their bytes), the allocations (wp.zeros/wp.empty and bytes), wp.copy and host->device
assigns.  Each launch is followed by wp.synchronize, so the launch times are kernel times (plus, on CUDA, a
launch latency each); the phase times are what the phase costs with those syncs.

    python tools/nuclei_overhead_profile.py --n 96 --count 1000 --steps 3 [--device cuda] [--json out.json]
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


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=96)
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=3)
    ap.add_argument("--lead", type=int, default=2)
    ap.add_argument("--device", default="cpu", help="cpu or cuda (each launch is timed with a synchronize after it)")
    ap.add_argument("--json", default="")
    a = ap.parse_args(argv)
    meter = Meter()
    wp.init()
    case = bench_case(a.n, a.count)
    fl = make_fluid(case, a.device)
    nu = make_nuclei(case, a.device)
    nu.couple(fl)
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
           "phase_ms": {k: 1e3 * v / S for k, v in phases.items()},
           "launch_ms": {k: 1e3 * v / S for k, v in sorted(meter.launch_s.items(), key=lambda kv: -kv[1])},
           "launches_per_step": {k: v / S for k, v in meter.launch_n.items()},
           "radix_sort_ms": 1e3 * meter.sort_s / S,
           "host_per_step": {k: v / S for k, v in meter.c.items()}}
    txt = json.dumps(out, indent=1)
    print(txt)
    if a.json:
        Path(a.json).write_text(txt)


if __name__ == "__main__":
    main()
