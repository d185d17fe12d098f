"""Viscous right-hand side of one RK stage on the same card in the same call, every kernel version on a case's
real grid and initial primitives (plus a random velocity):

* ``legacy``: tools/visc_legacy_kernel.py (b1e3326): one launch per axis, every face recomputing both cells'
  tangential gradients;
* ``stored``: tools/visc_stored_kernel.py (c479577: 42c4ac0's stored cell gradients + one divergence launch,
  4D arrays; 7.34 ms a stage on an H100 against legacy's 9.34);
* ``new``: the solver's kernels (kernels/fluid/viscous.py: flat arrays, selects for the side rules, only the
  stress's own entries; 2026-12-25, visc-fast);
* ``new_rNN``: the same with add_viscous_divergence built with at most NN registers a thread (``--max-registers``;
  default 48: 5 blocks of 256 per SM instead of 4 at its natural 64, for 64 bytes of spill on sm_90).

    python tools/visc_kernel_bench.py CASE [--param name=value ...] [--set a.b=value ...] [--reps 20]
                                      [--device cuda] [--max-registers 48 ...] [--only legacy,stored,new]

Prints per version the time of one evaluation (gradients + divergence) and of each kernel alone (CUDA: events
around ``--reps`` launches after 3 warm ones, the right-hand side not zeroed in between; CPU: the wall clock),
twice (all versions, then all again: the run-to-run spread), each as soon as measured, then one summary line per
version with the speed-ups legacy/this and stored/this and how its right-hand side compares with legacy's: on
the CPU they must be equal bit for bit (exit 1 otherwise); on CUDA the compiler may contract multiply-adds
differently in the restructured code, so the largest difference is printed and only a gross one (> 1e-3 of the
largest |rhs|) fails.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from kernel_profile import case_arguments, run_all, stirred_fluid, time_launches  # noqa: E402  (this folder is first on sys.path)


def main(argv=None) -> int:
    ap = case_arguments(argparse.ArgumentParser(description=__doc__.splitlines()[0]))
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--max-registers", type=int, action="append", default=None,
                    help="register caps of extra 'new' variants (default 48; 0: none)")
    ap.add_argument("--only", default="", help="comma-separated versions to run (default all)")
    a = ap.parse_args(argv)
    caps = [r for r in (a.max_registers if a.max_registers is not None else [48]) if r > 0]

    import warp as wp

    import visc_legacy_kernel
    import visc_stored_kernel
    from gpucav.kernels.fluid import kernels_for, viscous

    sim, sv, _state = stirred_fluid(a)
    if not sv.viscous:
        print(f"{a.case}: not viscous")
        return 2
    g, real = sv.grid, sv.real
    cells = (tuple(g.cells) + (1, 1, 1))[:3]
    tag = f"{real.__name__}_n{sv.nmat}_d{sv.dim}"

    def namespace(module, name, **kw):
        ns = SimpleNamespace(real=real, N=sv.nmat, D=sv.dim, vec3r=kernels_for(real).vec3r,
                             module=f"gpucav_visc_bench_{name}_{tag}")
        module.build(real, ns, **kw)
        return ns

    versions = {}  # name: (rhs array, {kernel: launch function})
    legacy = namespace(visc_legacy_kernel, "legacy")
    rhs_legacy = wp.zeros_like(sv.rhs)

    def legacy_div():
        for ax in range(sv.dim):
            wp.launch(legacy.add_viscous_divergence, dim=g.interior_shape, device=sv.device,
                      inputs=[sv.w, sv.visc, ax, sv.axisymmetric, g.cells[ax], *sv.faces, *g.halos],
                      outputs=[rhs_legacy])

    versions["legacy"] = (rhs_legacy, {"divergence (one launch per axis)": legacy_div})
    stored = namespace(visc_stored_kernel, "stored")
    rhs_stored, grad_stored = wp.zeros_like(sv.rhs), wp.zeros_like(sv.visc_grad)

    def stored_grad():
        wp.launch(stored.viscous_cell_gradients, dim=g.interior_shape, device=sv.device,
                  inputs=[sv.w, *sv.faces, *g.halos], outputs=[grad_stored])

    def stored_div():
        wp.launch(stored.add_viscous_divergence, dim=g.interior_shape, device=sv.device,
                  inputs=[sv.w, sv.visc, grad_stored, sv.axisymmetric, *cells, sv.open_sides, sv.wrap_sides,
                          *sv.faces, *g.halos], outputs=[rhs_stored])

    versions["stored"] = (rhs_stored, {"viscous_cell_gradients": stored_grad, "add_viscous_divergence": stored_div})
    sy, sz, plane, w_flat, grad_flat, _ = sv._visc_flat()
    geo = (*sv.faces, *g.halos)
    for name, kv in [("new", sv.kv)] + [(f"new_r{r}", namespace(viscous, f"r{r}", max_registers=r)) for r in caps]:
        rhs = wp.zeros_like(sv.rhs)
        rhs_flat = rhs.flatten()

        def new_grad(kv=kv):
            wp.launch(kv.viscous_cell_gradients, dim=g.interior_shape, device=sv.device,
                      inputs=[w_flat, *geo, sy, sz, plane], outputs=[grad_flat])

        def new_div(kv=kv, rhs_flat=rhs_flat):
            wp.launch(kv.add_viscous_divergence, dim=g.interior_shape, device=sv.device,
                      inputs=[w_flat, sv.visc, grad_flat, sv.axisymmetric, *cells, sv.open_sides, sv.wrap_sides,
                              *geo, sy, sz, plane], outputs=[rhs_flat])

        versions[name] = (rhs, {"viscous_cell_gradients": new_grad, "add_viscous_divergence": new_div})
    if a.only:
        keep = {"legacy", *a.only.split(",")}  # legacy: the reference of the comparison
        versions = {k: v for k, v in versions.items() if k in keep}
    if sv.open_sides:
        print("note: MPI-internal sides; the 'new' timing leaves out viscous_halo_gradients")

    cuda = wp.get_device(sv.device).is_cuda

    def timed(fn) -> float:
        return time_launches(fn, a.reps, sv.device)


    t0 = time.perf_counter()
    for name, (_, kernels) in versions.items():  # compile (first launch) outside the timings
        run_all(kernels)()
    wp.synchronize()
    print(f"built and ran each version once in {time.perf_counter() - t0:.1f} s", flush=True)
    rounds = []
    for n in range(2):
        t = {}
        for name, (_, kernels) in versions.items():
            t[name] = {"total": timed(run_all(kernels))}
            if len(kernels) > 1:
                for kname, fn in kernels.items():
                    t[name][kname] = timed(fn)
            print(f"round {n + 1} {name}: " + ", ".join(f"{k} {v:.3f}" for k, v in t[name].items()) + " ms",
                  flush=True)
        rounds.append(t)

    # the comparison: one evaluation each from a zero right-hand side
    results = {}
    for name, (rhs, kernels) in versions.items():
        rhs.zero_()
        run_all(kernels)()
        results[name] = rhs.numpy()
    ref = results["legacy"]
    scale = float(np.abs(ref).max())
    print(f"{a.case} on {wp.get_device(sv.device).name}: {g.cell_count} cells, {sv.nmat} material(s), {sv.dim}D, "
          f"{real.__name__}, scratch {sv.visc_grad.capacity / 1e6:.1f} MB; one viscous rhs evaluation, ms "
          f"(round 1 / round 2; {a.reps} reps each), max |rhs| {scale:.3e}:")
    ok = True
    for name in versions:
        tot = [r[name]["total"] for r in rounds]
        mean = 0.5 * sum(tot)
        line = f"  {name:8s} {tot[0]:7.3f} {tot[1]:7.3f}"
        for kname, short in (("viscous_cell_gradients", "grad"), ("add_viscous_divergence", "div")):
            if kname in rounds[0][name]:
                line += f" | {short} {rounds[0][name][kname]:7.3f} {rounds[1][name][kname]:7.3f}"
        for base in ("legacy", "stored"):
            if base in versions and base != name:
                line += f" | {base}/this {0.5 * sum(r[base]['total'] for r in rounds) / mean:5.2f}"
        if name != "legacy":
            same = bool(np.array_equal(ref, results[name]))
            diff = float(np.abs(ref - results[name]).max())
            line += f" | rhs {'bitwise equal' if same else f'max |diff| {diff:.2e}'}"
            ok = ok and (same if not cuda else diff <= 1e-3 * scale)
        print(line)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
