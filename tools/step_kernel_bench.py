"""The time-step limit kernels and the split path's stage update before and after step-fast, on the same card
in the same call, on a case's real grid and initial primitives (plus a seeded random velocity, so that the rates
vary from cell to cell and the viscous stresses are not zero):

* ``stored``: tools/step_stored_kernels.py (b61c743): max_signal_rate / max_viscous_rate with one
  ``wp.atomic_max`` per cell (a compare-and-swap loop on CUDA), update_stage reading every row of the extra
  (viscous) right-hand side;
* ``new``: the solver's kernels (kernels/fluid/diagnostics.py, viscous.py, update.py; 2026-12-25, step-fast):
  a block's maximum by wp.tile_max, then one atomic_max per block of 256 cells (gpucav.kernels.launch.reduce_launch);
  update_stage reading the extra rows from ``extra_from`` on (3N with viscosity and no source).

    python tools/step_kernel_bench.py CASE [--param name=value ...] [--set a.b=value ...] [--reps 20]
                                      [--device cuda] [--no-update]

Prints per version the time of each rate kernel's launch (with the one-value memset of its output that the
solver does before it; CUDA: events around ``--reps`` calls after 3 warm ones; CPU: the wall clock), twice (the
run-to-run spread), and whether the maxima are the same: they must be equal bit for bit on the CPU and on CUDA
(a maximum is exact and both versions evaluate the same per-cell expression; only the order of the maxima
differs).  Then (unless ``--no-update``) both update_stage versions: one stage (a = b = 1/2, the case's dt)
from the same inputs, whose q_out and w must be equal bit for bit (on CUDA too: the skipped rows added +0),
and the time of a launch with dt = 0 (repeated launches keep the state) with its effective bandwidth from the
bytes a cell must move (each value read or written once: w's alpha and p, D (NV + 1) face values, q0, q1, the
extra rows read, q_out, the NP primitives).  Exit 1 if anything differs.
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

from kernel_profile import case_arguments, stirred_fluid, time_launches  # noqa: E402


def main(argv=None) -> int:
    ap = case_arguments(argparse.ArgumentParser(description=__doc__.splitlines()[0]))
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--no-update", action="store_true", help="skip the update_stage bandwidth line")
    a = ap.parse_args(argv)

    import warp as wp

    import step_stored_kernels
    from gpucav.kernels.fluid import kernels_for
    from gpucav.kernels.launch import reduce_launch

    sim, sv, state = stirred_fluid(a)
    g, real, dev = sv.grid, sv.real, sv.device

    # the frozen kernels in a module of their own
    ns = SimpleNamespace(cell_rho_c=kernels_for(real).cell_rho_c, N=sv.nmat, D=sv.dim,
                         module=f"gpucav_step_bench_stored_{real.__name__}_n{sv.nmat}_d{sv.dim}")
    step_stored_kernels.build_signal(real, ns)
    if sv.viscous:
        step_stored_kernels.build_viscous(real, ns)
    upd = {}  # update_stage versions with the stage module's helpers, each in a module of its own
    for name, kw in (("stored", {}), ("stored_r64", {"max_registers": 64}), ("stored_jk", {"swap_jk": True})):
        nu = SimpleNamespace(**vars(sv.ks))
        nu.module = f"{ns.module}_update_{name}"
        step_stored_kernels.build_update(real, nu, **kw)
        upd[name] = (nu.update_stage, kw.get("swap_jk", False))

    shape = g.interior_shape
    dims, bd, extents = reduce_launch(shape, dev)
    sig_in = [sv.w, sv.mat, sv.nmat, sv.dim, *sv.faces, *g.halos]
    out = {name: {"signal": wp.zeros(1, dtype=real, device=dev), "viscous": wp.zeros(1, dtype=real, device=dev)}
           for name in ("stored", "new")}

    def launch(name, which):
        o = out[name][which]
        if which == "signal":
            k, inputs = (ns.max_signal_rate, sig_in) if name == "stored" else (sv.k.max_signal_rate,
                                                                                 sig_in + extents)
        else:
            vin = [sv.w, sv.visc, *sv.faces, *g.halos]
            k, inputs = (ns.max_viscous_rate, vin) if name == "stored" else (sv.kv.max_viscous_rate, vin + extents)
        if name == "stored":
            def fn():
                o.zero_()
                wp.launch(k, dim=shape, device=dev, inputs=inputs, outputs=[o])
        else:
            def fn():
                o.zero_()
                wp.launch(k, dim=dims, block_dim=bd, device=dev, inputs=inputs, outputs=[o])
        return fn

    which = ["signal"] + (["viscous"] if sv.viscous else [])
    kernels = {name: {f"max_{x}_rate": launch(name, x) for x in which} for name in out}
    cuda = wp.get_device(dev).is_cuda

    t0 = time.perf_counter()
    for ks in kernels.values():  # compile (first launch) outside the timings
        for fn in ks.values():
            fn()
    wp.synchronize()
    print(f"built and ran each version once in {time.perf_counter() - t0:.1f} s", flush=True)
    rounds = []
    for n in range(2):
        t = {}
        for name, ks in kernels.items():
            t[name] = {k: time_launches(fn, a.reps, dev) for k, fn in ks.items()}
            print(f"round {n + 1} {name}: " + ", ".join(f"{k} {v:.3f}" for k, v in t[name].items()) + " ms",
                  flush=True)
        rounds.append(t)
    for ks in kernels.values():
        for fn in ks.values():
            fn()
    wp.synchronize()
    print(f"{a.case} on {wp.get_device(dev).name}: {g.cell_count} cells, {sv.nmat} material(s), {sv.dim}D, "
          f"{real.__name__}; ms a launch (round 1 / round 2; {a.reps} reps each):")
    ok = True
    for k in kernels["new"]:
        old = [r["stored"][k] for r in rounds]
        new = [r["new"][k] for r in rounds]
        x = out["stored"][k.split("_")[1]].numpy()[0]
        y = out["new"][k.split("_")[1]].numpy()[0]
        same = x.tobytes() == y.tobytes()
        ok = ok and same
        print(f"  {k:17s} stored {old[0]:7.3f} {old[1]:7.3f} | new {new[0]:7.3f} {new[1]:7.3f} | "
              f"stored/new {sum(old) / sum(new):5.2f} | max {float(x)!r} vs {float(y)!r}: "
              f"{'bitwise equal' if same else 'DIFFERENT'}")
    if not a.no_update:
        ok = update_stage_compare(sv, state, a.reps, upd) and ok
    return 0 if ok else 1


def update_stage_compare(sv, state, reps: int, stored: dict) -> bool:
    """update_stage before (``stored``: tools/step_stored_kernels.py, every extra row read, and its candidates
    stored_r64 / stored_jk) and after (the solver's: rows from ``extra_from`` on) on the same inputs; prints the
    times, the effective bandwidths, and whether q_out and w are the same as stored's bit for bit (returned)."""
    import warp as wp

    g, real, dev, ks = sv.grid, sv.real, sv.device, sv.ks
    fl = sv.face_fluxes()
    extra = sv._extra_rhs(state.q, 0.0)
    fx, fy, fz = (fl + [fl[0]] * 3)[:3]
    ex = sv.rhs if extra else fx
    kern = {name: k for name, (k, _) in stored.items()}
    kern["new"] = ks.update_stage
    flags = {name: (1 if extra else 0) for name in stored}
    flags["new"] = sv.extra_from if extra else sv.nvar
    nk, nj, ni = g.interior_shape
    dims = {name: ((nj, nk, ni) if swap else (nk, nj, ni)) for name, (_, swap) in stored.items()}
    dims["new"] = (nk, nj, ni)
    w_in = wp.clone(sv.w)
    dt = sv.max_dt(0.3)  # a 3D CFL number (dim x cfl <= 1)

    def launch(name, w, q_out, a, b, dts):
        wp.launch(kern[name], dim=dims[name], device=dev,
                  inputs=[w, fx, fy, fz, state.q, state.q, ex, flags[name], sv.mat, *sv.faces, sv.axisymmetric,
                          *g.halos, real(a), real(b), real(dts), real(sv.cfg.alpha_min), sv.cfg.relax_iterations,
                          real(sv.relax_tolerance), real(np.finfo(sv.np_real).eps), sv.clock, 0],
                  outputs=[q_out, sv.counters])

    # the comparison: one stage (a, b of SSP-RK2's second stage, the case's dt) from the same inputs
    res = {}
    for name in kern:
        w, q_out = wp.clone(w_in), wp.zeros_like(state.q)
        launch(name, w, q_out, 0.5, 0.5, dt)
        res[name] = (q_out.numpy(), w.numpy())
    same = {name: all(x.tobytes() == y.tobytes() for x, y in zip(res["stored"], res[name])) for name in kern}
    for name in kern:
        if not same[name]:  # how far (the largest difference relative to the largest |value| of each row)
            rel = max(float(np.nanmax(np.abs(x - y).reshape(len(x), -1).max(axis=1)
                                      / np.maximum(np.abs(x).reshape(len(x), -1).max(axis=1), 1e-300)))
                      for x, y in zip(res["stored"], res[name]))
            print(f"  update_stage {name}: differs from stored, max |diff| / max |row| {rel:.2e}")
    # the timing: dt = 0, a = 0, b = 1 (q_out = relax(q): repeated launches keep the state), twice
    nv, d, n = sv.nvar, sv.dim, sv.nmat
    size = np.dtype(sv.np_real).itemsize
    times = {name: [] for name in kern}
    for _ in range(2):
        for name in kern:
            w, q_out = wp.clone(w_in), wp.zeros_like(state.q)
            times[name].append(time_launches(lambda: launch(name, w, q_out, 0.0, 1.0, 0.0), reps, dev))
    print(f"  update_stage, ms a launch (round 1 / round 2), dt {dt:.3e}, extra "
          f"{'rows from ' + str(flags['new']) + ' (new)' if extra else 'absent'}:")
    for name in kern:
        rows = (nv - (flags[name] if name == "new" else 0)) if extra else 0
        values = (n + 1) + d * (nv + 1) + 2 * nv + rows + nv + (2 * n + d + 1)
        gb = g.cell_count * values * size / 1e9
        ms = 0.5 * sum(times[name])
        print(f"    {name:10s} {times[name][0]:7.3f} {times[name][1]:7.3f} | stored/this "
              f"{0.5 * sum(times['stored']) / ms:5.2f} | {values} values = {values * size} B a cell ({rows} extra "
              f"rows), {gb / ms:.3g} TB/s effective | q_out, w {'bitwise equal' if same[name] else 'DIFFERENT'}",
              flush=True)
    return all(same.values())


if __name__ == "__main__":
    sys.exit(main())
