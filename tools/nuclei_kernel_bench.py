"""The nuclei's hot kernels, old (tools/nuclei_stored_kernel.py: e53e756 = b61c743, frozen) against new
(kernels/nuclei, the solver's), on the same card in the same call, on the bench's state
(gpucav/benches/nuclei.py bench_case after ``--lead`` coupled steps):

* ``sample``: sample_differences + sample_fluid_sorted (the thread order of the last sort);
* ``step``: step_nuclei (Dormand-Prince), each launch after a copy of the state it updates in place from a
  snapshot (the copy alone is timed too: ``restore``); ``new_sorted``: step_nuclei_sorted in the order of the
  last step's tries per nucleus;
* ``new_rNN`` (sample, step): the new kernel built with at most NN registers a thread (``--sample-regs`` /
  ``--step-regs``; on CUDA by default 80 and 128: one more block of 256 an SM, for spill);
* ``rows``: deposit_rows (the new one writes DepositRows' quantity-major geo / rec; compared quantity by
  quantity);
* ``gather``: deposit_gather_near on the last deposit's near mask and lb, each version on the rows its own
  deposit_rows made.

    python tools/nuclei_kernel_bench.py [--n 256] [--count 1000000] [--device cuda] [--reps 10] [--lead 2]
                                        [--kernel-width 1.0] [--max-stencil 4] [--precision float32]
                                        [--only sample,step,rows,gather] [--sample-regs 80] [--step-regs 128]

Prints each timing as it is measured (CUDA: events around ``--reps`` launches after 3 warm ones; CPU: the wall
clock), two rounds, then per kernel old / new ms, old/new, and whether every output array is equal bit for bit.
On the CPU they must be (exit 1 otherwise); on CUDA nvcc may contract multiply-adds differently in the
restructured code, so the largest relative difference is printed and only a gross one (> 1e-6 of the output's
largest value; a wrong term moves O(1)) fails -- except for step, which is only reported there (a different
contraction can flip a sub-step's acceptance, which changes that nucleus' tries and moves its R by ~rtol).
A small CPU check: ``--device cpu --n 16 --count 300 --reps 1`` (tests/test_nuclei_kernel_bench.py runs that,
and one with ``--kernel-width 2.5 --max-stencil 8`` for the sample's per-cell x weights).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from types import SimpleNamespace

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

import numpy as np  # noqa: E402

STEP_INOUT = ("pos", "vel", "R", "Rd", "Rdd", "hlast", "ext")  # step_nuclei's in-place arrays
SAMPLE_OUT = ("p_new", "u_s", "gp_s", "om_s", "a_s")
ROW_FIELDS = ("home", "span", "wgt", "zprod", "vol", "vrate", "vacc", "force", "rdep")


def build(a):
    """The bench's fluid + nuclei modules after ``a.lead`` coupled steps on ``a.device``."""
    import warp as wp

    from gpucav.benches.nuclei import advance_coupled, bench_case
    from gpucav.fluid.adapter import make_module as make_fluid
    from gpucav.nuclei.adapter import make_module as make_nuclei

    wp.config.quiet = True
    wp.init()
    case = bench_case(a.n, a.count, precision=a.precision, kernel_width=a.kernel_width)
    case = dataclasses.replace(case, nuclei=dataclasses.replace(case.nuclei, max_stencil=a.max_stencil))
    fl = make_fluid(case, a.device)
    nu = make_nuclei(case, a.device)
    nu.couple(fl)
    t = 0.0
    for _ in range(a.lead):
        t += advance_coupled(fl, nu, t)
    return fl, nu, t


def capped(real, part: str, regs: int) -> SimpleNamespace:
    """kernels/nuclei's projection (sample_fluid_sorted) or dynamics (step_nuclei) kernels built with at most
    ``regs`` registers a thread (cuda_max_registers; the CPU build ignores it), in a module of their own."""
    from gpucav.kernels.nuclei import dynamics, projection

    ns = SimpleNamespace(real=real, module=f"gpucav_nuclei_bench_{part}_r{regs}_{real.__name__}", NFIELD=7)
    (projection if part == "sample" else dynamics).build(real, ns, max_registers=regs)
    return ns


def versions(nu, fl, t: float, dt: float, sample_regs=(), step_regs=()):
    """{kernel: {version: (launch function, {output name: array})}} for 'old', 'new' and the variants."""
    import warp as wp

    import nuclei_stored_kernel
    from gpucav.kernels.nuclei.projection import deposit_rows_alloc

    s = nu.solver
    dev = s.device
    new = s.k
    old = nuclei_stored_kernel.kernels_for(s.k.real)
    w, nmat = nu.view.w, nu.view.nmat
    ip, iu = 2 * nmat + 3, 2 * nmat
    nx, ny, nz = s.grid.cells
    out = {"sample": {}, "step": {}, "rows": {}, "gather": {}}
    like = wp.empty_like

    # sample: the solver's own order (the last sort by home cell), each version into its own arrays
    for name, k in [("old", old), ("new", new)] + [(f"new_r{r}", capped(new.real, "sample", r)) for r in sample_regs]:
        dd = wp.zeros((6,) + tuple(w.shape[1:]), dtype=wp.float64, device=dev)
        res = {f: like(getattr(s, f)) for f in SAMPLE_OUT}

        def sample(k=k, dd=dd, res=res):
            wp.launch(k.sample_differences, dim=(nz, ny, nx), device=dev, inputs=[w, ip, iu, s._h, s._dx],
                      outputs=[dd])
            wp.launch(k.sample_fluid_sorted, dim=s.capacity, device=dev,
                      inputs=[s.order, w, s.field, dd, s.pos, s.active, s.sigma, s.home, s.znorm, ip, iu, s._lo,
                              s._dx, s._n, s._h, int(s.cfg.max_stencil)],
                      outputs=[res[f] for f in SAMPLE_OUT])

        out["sample"][name] = (sample, res)

    # step: from a snapshot of its in-place arrays, restored before every launch
    snap = {f: wp.clone(getattr(s, f)) for f in STEP_INOUT}
    c = s.cfg
    def liquid_and_outputs(k):
        """The solver's liquid as kernel set k's struct, fresh copies of the step's in-place arrays and outputs."""
        L = k.Liquid()
        for f in ("rho", "c", "mu", "sigma", "pv", "k", "lift", "g", "move", "mix"):
            setattr(L, f, getattr(s.L, f))
        st = {f: like(getattr(s, f)) for f in STEP_INOUT}
        return L, st, dict(st, counters=wp.zeros_like(s.counters), substeps=wp.zeros_like(s.substeps),
                           omega=wp.zeros_like(s.omega))

    for name, k in [("old", old), ("new", new)] + [(f"new_r{r}", capped(new.real, "step", r)) for r in step_regs]:
        L, st, res = liquid_and_outputs(k)

        def step(k=k, L=L, st=st, res=res):
            for f in STEP_INOUT:
                wp.copy(st[f], snap[f])
            res["counters"].zero_()
            res["omega"].zero_()
            wp.launch(k.step_nuclei, dim=s.capacity, device=dev,
                      inputs=[st["pos"], st["vel"], st["R"], st["Rd"], st["Rdd"], s.R0, s.pg0, s.active,
                              st["hlast"], s.p_old, s.p_new, s.u_s, s.gp_s, s.om_s, s.a_s, s.sigma, L, float(t),
                              float(dt), float(c.rtol), float(c.atol_radius), float(c.atol_velocity),
                              int(c.max_substeps)],
                      outputs=[st["ext"], res["counters"], res["substeps"], res["omega"]])

        out["step"][name] = (step, res)

    # step, sorted: thread t steps nucleus order[t], order = the nuclei sorted by their sub-step count of the last
    # step (a radix sort of 1e6 int keys; the sort and its copies are inside the timing)
    cap = s.capacity
    keys, vals = wp.empty(2 * cap, dtype=wp.int32, device=dev), wp.empty(2 * cap, dtype=wp.int32, device=dev)
    iota = wp.array(np.arange(cap, dtype=np.int32), device=dev)
    last = wp.clone(s.substeps)
    L, st, res = liquid_and_outputs(new)

    def step_sorted(L=L, st=st, res=res):
        for f in STEP_INOUT:
            wp.copy(st[f], snap[f])
        res["counters"].zero_()
        res["omega"].zero_()
        wp.copy(keys, last, count=cap)
        wp.copy(vals, iota, count=cap)
        wp.utils.radix_sort_pairs(keys, vals, cap)
        wp.launch(new.step_nuclei_sorted, dim=cap, device=dev,
                  inputs=[vals, st["pos"], st["vel"], st["R"], st["Rd"], st["Rdd"], s.R0, s.pg0, s.active,
                          st["hlast"], s.p_old, s.p_new, s.u_s, s.gp_s, s.om_s, s.a_s, s.sigma, L, float(t),
                          float(dt), float(c.rtol), float(c.atol_radius), float(c.atol_velocity),
                          int(c.max_substeps)],
                  outputs=[st["ext"], res["counters"], res["substeps"], res["omega"]])

    out["step"]["new_sorted"] = (step_sorted, res)

    def restore():
        for f in STEP_INOUT:
            wp.copy(out["step"]["new"][1][f], snap[f])
        out["step"]["new"][1]["counters"].zero_()
        out["step"]["new"][1]["omega"].zero_()

    # deposit rows and gather: the last deposit's sort, mask and scan
    reach = int(s.maxima.numpy()[0])
    width = 2 * reach + 1
    (na, _), (_, lb) = s._near, s._lb
    for name, k, alloc in (("old", old, nuclei_stored_kernel.deposit_rows_alloc), ("new", new, deposit_rows_alloc)):
        rows = alloc(s.capacity, width, dev)
        for f in (ROW_FIELDS if name == "old" else ("geo", "rec")):  # the entries the kernel does not write: 0
            getattr(rows, f).zero_()

        def fill(k=k, rows=rows):
            wp.launch(k.deposit_rows, dim=s.capacity, device=dev,
                      inputs=[s.order, s.active, s.pos, s.sigma, s.home, s.znorm, s.vol, s.vrate, s.vacc, s.force,
                              s._lo, s._dx, int(s.cfg.max_stencil), rows])

        out["rows"][name] = (fill, (lambda rows=rows: row_fields(rows, width)))
        field = wp.zeros_like(s.field)

        def gather(k=k, field=field, rows=rows):  # each gather reads its own kind's rows (made by fill first)
            wp.launch(k.deposit_gather_near, dim=(nz, ny, nx), device=dev,
                      inputs=[na, lb, rows, s._dx, s._n, reach], outputs=[field])

        out["gather"][name] = (gather, {"field": field})
    return out, restore


def row_fields(rows, width: int) -> dict:
    """The DepositRows' quantities by name as numpy arrays, of either layout: the frozen one (an array each,
    nucleus-major) or kernels/nuclei/projection.py's quantity-major geo / rec (REC_HEAD rows, then the three kernel
    tables; transposed here)."""
    if not hasattr(rows, "rec"):
        return {f: getattr(rows, f).numpy() for f in ROW_FIELDS}
    from gpucav.kernels.nuclei.projection import REC_HEAD

    geo, rec = rows.geo.numpy().T, rows.rec.numpy().T
    return {"home": geo[:, 0:3], "span": geo[:, 3:6], "wgt": rec[:, REC_HEAD:].reshape(len(rec), 3, width),
            "zprod": rec[:, 0], "vol": rec[:, 1], "vrate": rec[:, 2], "vacc": rec[:, 3], "force": rec[:, 4:7],
            "rdep": rec[:, 7]}


def lockstep(x: np.ndarray) -> float:
    """The useful share of a warp's lanes when each warp of 32 consecutive threads runs as many sub-steps as its
    slowest thread (thread t doing x[t] tries)."""
    grp = np.concatenate([x, np.zeros(-len(x) % 32, dtype=x.dtype)]).reshape(-1, 32)
    return float(x.sum()) / max(float(32 * grp.max(axis=1).sum()), 1.0)


def substep_report(last: np.ndarray, now: np.ndarray, active: np.ndarray) -> str:
    """This step's tries per nucleus and the lock-step share in slot order (step_nuclei) and in the order of the
    last step's counts (step_nuclei_sorted: the radix sort is stable, as np.argsort's 'stable')."""
    sub = now[active != 0]
    order = np.argsort(last, kind="stable")
    return (f"tries this step: mean {sub.mean():.2f}, max {sub.max()}; warp lock-step share in slot order "
            f"{lockstep(now):.0%}, in the last step's order {lockstep(now[order]):.0%} (ideal, this step's own order: "
            f"{lockstep(np.sort(now)):.0%})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--count", type=int, default=1000000)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--reps", type=int, default=10)
    ap.add_argument("--lead", type=int, default=2, help="coupled steps before the kernels are timed")
    ap.add_argument("--kernel-width", type=float, default=1.0)
    ap.add_argument("--max-stencil", type=int, default=4, help="the bench's cap (bench_case: 4)")
    ap.add_argument("--precision", default="float32", choices=("float32", "float64"))
    ap.add_argument("--only", default="", help="comma-separated kernels (sample,step,rows,gather; default all)")
    ap.add_argument("--sample-regs", type=int, action="append", default=None,
                    help="register caps of extra sample variants new_rNN (default on CUDA: 80, i.e. 3 blocks of "
                         "256 an SM instead of 2; on the CPU none; 0: none)")
    ap.add_argument("--step-regs", type=int, action="append", default=None,
                    help="register caps of extra step_nuclei variants (default on CUDA: 128, 2 blocks instead of 1)")
    a = ap.parse_args(argv)
    cuda = a.device.startswith("cuda")
    sample_regs = [r for r in (a.sample_regs if a.sample_regs is not None else ([80] if cuda else [])) if r > 0]
    step_regs = [r for r in (a.step_regs if a.step_regs is not None else ([128] if cuda else [])) if r > 0]

    import warp as wp

    from kernel_profile import time_launches

    t0 = time.perf_counter()
    fl, nu, t = build(a)
    dt = min(fl.max_dt(t), nu.max_dt(t))
    kernels, restore = versions(nu, fl, t, dt, sample_regs, step_regs)
    for vs in kernels.values():  # compile (first launch) outside the timings; every kernel once (the gathers read
        for fn, _ in vs.values():  # the rows that their deposit_rows made)
            fn()
    wp.synchronize()
    if a.only:
        kernels = {k: v for k, v in kernels.items() if k in a.only.split(",")}
    s = nu.solver
    active = int(s.active.numpy().sum())
    dev = wp.get_device(s.device)
    print(f"set-up and first launches {time.perf_counter() - t0:.1f} s: {a.n}^3 {a.precision}, {active} active nuclei,"
          f" kernel width {a.kernel_width}, max stencil {a.max_stencil}, reach {int(s.maxima.numpy()[0])}, "
          f"dt {dt:.3e} s on {dev.name}", flush=True)
    last_counts = s.substeps.numpy()  # the last lead step's tries per slot (inactive slots 0)
    rounds = []
    for r in range(2):
        tr = {}
        for kname, vs in kernels.items():
            for vname, (fn, _) in vs.items():
                tr[(kname, vname)] = time_launches(fn, a.reps, s.device)
                print(f"round {r + 1} {kname} {vname}: {tr[(kname, vname)]:.3f} ms", flush=True)
        if "step" in kernels:
            tr[("step", "restore")] = time_launches(restore, a.reps, s.device)
            print(f"round {r + 1} step restore (copies only): {tr[('step', 'restore')]:.3f} ms", flush=True)
        rounds.append(tr)

    # the comparison: one more launch each, all outputs
    ok = True
    print(f"ms a launch (round 1 / round 2, {a.reps} reps each); old = tools/nuclei_stored_kernel.py, "
          "new = kernels/nuclei:")
    for kname, vs in kernels.items():
        got = {}
        for vname, (fn, res) in vs.items():
            fn()
            wp.synchronize()
            got[vname] = res() if callable(res) else {f: arr.numpy() for f, arr in res.items()}
        told = [rd[(kname, "old")] for rd in rounds]
        for vname in vs:
            if vname == "old":
                continue
            same = all(np.array_equal(got["old"][f], got[vname][f], equal_nan=True) for f in got["old"])
            worst, nonzero = 0.0, 0
            for f in got["old"]:
                x = np.asarray(got["old"][f], dtype=np.float64)
                y = np.asarray(got[vname][f], dtype=np.float64)
                scale = float(np.nanmax(np.abs(x))) if x.size else 0.0
                nonzero += scale > 0.0
                if scale > 0.0:
                    worst = max(worst, float(np.nanmax(np.abs(x - y))) / scale)
            tnew = [rd[(kname, vname)] for rd in rounds]
            line = (f"  {kname:7s} old {told[0]:8.3f} {told[1]:8.3f} | {vname} {tnew[0]:8.3f} {tnew[1]:8.3f} | "
                    f"old/{vname} {sum(told) / sum(tnew):5.2f} | "
                    + ("bitwise equal" if same else f"max |diff| / max |old| {worst:.2e}")
                    + f" ({nonzero} of {len(got['old'])} outputs not all zero)")
            if kname == "step":
                line += f" | restore {rounds[0][('step', 'restore')]:.3f} {rounds[1][('step', 'restore')]:.3f}"
            print(line)
            if kname == "step" and vname == "new_sorted":
                print("          " + substep_report(last_counts, got["new"]["substeps"], s.active.numpy()))
            # CUDA: step is reported, not judged -- another multiply-add contraction can flip a sub-step's
            # acceptance (err near 1), which changes that nucleus' tries and moves its R by ~rtol
            ok = ok and nonzero > 0 and (same if not dev.is_cuda else (kname == "step" or worst <= 1e-6))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
