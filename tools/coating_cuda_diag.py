#!/usr/bin/env python3
"""Which coating MPM kernel fails on CUDA, and does the frozen pre-unification solver fail too?

Runs ``--steps`` sub-steps of a small Johnson-Cook layer (the bench's set-up, ``--particles`` particles) with
every Taichi launch synchronous (CUDA_LAUNCH_BLOCKING=1 is set here before Taichi starts), so a CUDA error
is raised by the kernel that caused it and the traceback names it.  ``--solver legacy`` times the frozen copy
in tools/bench_legacy instead; ``--debug`` starts Taichi in debug mode (bounds checks on every ndarray access).
Prints one line ``RESULT ok|failed: ...``.  Used on the device machine (a CUDA error is sticky: one process per
variant).  Example: ``python tools/coating_cuda_diag.py --geometry axisymmetric --precision float64``.

``--profile`` instead times each kernel with Taichi's kernel profiler (asynchronous launches): ``--steps``
warm-up sub-steps, then ``--steps`` profiled ones, and prints the per-kernel table (total, count, mean) and the
sum, so the unified and the legacy solver can be compared kernel by kernel (run once per ``--solver``).
"""
from __future__ import annotations

import argparse
import os
import sys
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solver", choices=("new", "legacy"), default="new")
    ap.add_argument("--geometry", choices=("axisymmetric", "planar", "3d"), default="axisymmetric")
    ap.add_argument("--precision", choices=("float32", "float64"), default="float64")
    ap.add_argument("--particles", type=int, default=20000)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--debug", action="store_true")
    ap.add_argument("--init", action="append", default=[], metavar="KEY=VALUE",
                    help="extra ti.init option, e.g. advanced_optimization=false (repeatable)")
    ap.add_argument("--profile", action="store_true", help="per-kernel times (Taichi kernel profiler)")
    a = ap.parse_args(argv)
    if not a.profile:
        os.environ.setdefault("CUDA_LAUNCH_BLOCKING", "1")

    import taichi as ti

    extra = {"debug": True} if a.debug else {}
    if a.profile:
        extra["kernel_profiler"] = True
    for item in a.init:
        k, _, v = item.partition("=")
        extra[k] = {"true": True, "false": False}.get(v.lower(), v)
    if extra:
        init = ti.init

        def init_with(*args, **kw):
            kw.update(extra)
            return init(*args, **kw)

        ti.init = init_with
    from gpucav.coating import bench
    from gpucav.coating.options import Geometry
    from gpucav.device import select

    geo = Geometry(a.geometry)
    captured = {}

    def grab(Solver, cfg, device, precision, steps, min_yield, max_warmup):  # the bench's own set-up
        captured["cfg"] = cfg
        raise StopIteration

    real_time = bench._time
    bench._time = grab
    try:
        bench.run_bench(select(a.device), particles=a.particles, geometry=a.geometry, precision=a.precision)
    except StopIteration:
        pass
    finally:
        bench._time = real_time
    cfg = captured["cfg"]
    Solver = bench._legacy_solver(str(ROOT / "tools" / "bench_legacy"), geo) if a.solver == "legacy" \
        else bench.CoatingMPM
    label = f"{a.solver} {a.geometry} {a.precision} init={extra}"
    try:
        mpm = Solver(cfg, select(a.device), precision=a.precision)
        dt = 0.8 * mpm.stable_dt()
        t = 0.0

        def substeps(t):
            for _ in range(a.steps):
                mpm.substep(dt, mpm.synthetic_scale(t))
                t += dt
            mpm.ti.sync()
            return t

        t = substeps(t)
        if a.profile:  # the steps above were the warm-up (compiles included)
            ti.profiler.clear_kernel_profiler_info()
            t = substeps(t)
            ti.profiler.print_kernel_profiler_info("count")
            print(f"PROFILE {label}: {mpm.n} particles, {a.steps} sub-steps, kernel time "
                  f"{ti.profiler.get_kernel_profiler_total_time() * 1e3:.3f} ms "
                  f"({ti.profiler.get_kernel_profiler_total_time() / a.steps * 1e6:.1f} us per sub-step)")
        import numpy as np

        v = mpm.v.to_numpy()
        print(f"RESULT ok: {label}: {mpm.n} particles, {a.steps} sub-steps, max |v| {np.abs(v).max():.3e} m/s, "
              f"finite {bool(np.isfinite(v).all())}")
        return 0
    except Exception as e:  # noqa: BLE001 - the point is to report it
        tb = traceback.extract_tb(e.__traceback__)
        ours = [f"{Path(f.filename).name}:{f.lineno} {f.line}" for f in tb if "gpucav-site" not in f.filename
                and any(k in f.filename for k in ("/gpucav/", "/kernels/", "bench_legacy"))]
        print(f"RESULT failed: {label}: {type(e).__name__}: {str(e)[:300]}")
        print("  at: " + " <- ".join(reversed(ours[-4:])))
        return 1


if __name__ == "__main__":
    sys.exit(main())
