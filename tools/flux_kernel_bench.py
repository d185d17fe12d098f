"""Face fluxes of every axis on the same card in the same call, the kernel before and after flux-flat, on a case's
real grid and initial primitives (plus a seeded random velocity, so that no face is trivially at rest):

* ``stored``: tools/flux_stored_riemann.py (baaa104): one compute_face_flux with a run-time ``axis`` argument
  and 4D indices (Warp's negative-index wrap on each index);
* ``new``: the solver's kernels (kernels/fluid/riemann.py, 2026-12-25, flux-flat): compute_face_flux_x/_y/_z,
  the axis a compile-time constant, the stencil indices through ``nonneg``.

    python tools/flux_kernel_bench.py CASE [--param name=value ...] [--set a.b=value ...] [--reps 20]
                                      [--device cuda]

Prints per version the time of each axis's launch and of all axes together (CUDA: events around ``--reps``
launches after 3 warm ones; CPU: the wall clock), twice (the run-to-run spread), then whether the face fluxes
are the same.  On the CPU they must be equal bit for bit (exit 1 otherwise).  On CUDA, nvcc may contract
multiply-adds differently once the axis is a constant, so the largest difference relative to the largest |flux|
of each variable is printed, and only a gross one (> 1e-3) fails.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from kernel_profile import case_arguments, run_all, stirred_fluid, time_launches  # noqa: E402


def main(argv=None) -> int:
    ap = case_arguments(argparse.ArgumentParser(description=__doc__.splitlines()[0]))
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--device", default="cuda")
    a = ap.parse_args(argv)

    import warp as wp

    import flux_stored_riemann

    sim, sv, state = stirred_fluid(a)
    g, real = sv.grid, sv.real

    # the frozen kernel in a module of its own, with the solver's stage helpers (EOS, offsets)
    ns = SimpleNamespace(**vars(sv.ks))
    ns.module = f"gpucav_flux_bench_stored_{real.__name__}_n{sv.nmat}_d{sv.dim}"
    flux_stored_riemann.build(real, ns)
    stored_k = ns.compute_face_flux

    def dims(ax):
        d = list(g.interior_shape)
        d[2 - ax] += 1
        return tuple(d)

    tail = [sv.limiter, sv.riemann, sv.low_mach, real(sv.thinc_beta)]
    out = {name: [wp.zeros_like(sv.fluxes[0]) for _ in range(sv.dim)] for name in ("stored", "new")}

    def launch(name, ax):
        if name == "stored":
            return lambda: wp.launch(stored_k, dim=dims(ax), device=sv.device,
                                     inputs=[sv.w, sv.mat, sv.slope_weights[ax], ax, *g.halos, *tail],
                                     outputs=[out[name][ax]])
        return lambda: wp.launch(sv.ks.compute_face_flux[ax], dim=dims(ax), device=sv.device,
                                 inputs=[sv.w, sv.mat, sv.slope_weights[ax], *g.halos, *tail],
                                 outputs=[out[name][ax]])

    kernels = {name: {f"axis {ax}": launch(name, ax) for ax in range(sv.dim)} for name in out}
    cuda = wp.get_device(sv.device).is_cuda

    def timed(fn) -> float:
        return time_launches(fn, a.reps, sv.device)


    t0 = time.perf_counter()
    for ks in kernels.values():  # compile (first launch) outside the timings
        run_all(ks)()
    wp.synchronize()
    print(f"built and ran each version once in {time.perf_counter() - t0:.1f} s", flush=True)
    rounds = []
    for n in range(2):
        t = {}
        for name, ks in kernels.items():
            t[name] = {"all axes": timed(run_all(ks)), **{k: timed(fn) for k, fn in ks.items()}}
            print(f"round {n + 1} {name}: " + ", ".join(f"{k} {v:.3f}" for k, v in t[name].items()) + " ms",
                  flush=True)
        rounds.append(t)
    for ks in kernels.values():
        run_all(ks)()
    wp.synchronize()
    print(f"{a.case} on {wp.get_device(sv.device).name}: {g.cell_count} cells, {sv.nmat} material(s), {sv.dim}D, "
          f"{real.__name__}; face fluxes of all axes, ms (round 1 / round 2; {a.reps} reps each):")
    ok = True
    for name in kernels:
        tot = [r[name]["all axes"] for r in rounds]
        line = f"  {name:7s} {tot[0]:7.3f} {tot[1]:7.3f}"
        if name != "stored":
            base = 0.5 * sum(r["stored"]["all axes"] for r in rounds)
            line += f" | stored/this {base / (0.5 * sum(tot)):5.3f}"
        print(line)
    same = True
    rel = 0.0
    for ax in range(sv.dim):
        x, y = out["stored"][ax].numpy(), out["new"][ax].numpy()
        same = same and bool(np.array_equal(x, y, equal_nan=True))
        scale = np.maximum(np.abs(x).max(axis=(1, 2, 3)), np.finfo(x.dtype).tiny)[:, None, None, None]
        rel = max(rel, float(np.nanmax(np.abs(x - y) / scale)))
    print(f"  face fluxes {'bitwise equal' if same else f'differ: max |diff| / max |flux| {rel:.2e}'}")
    ok = same if not cuda else rel <= 1e-3
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
