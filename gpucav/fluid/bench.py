"""Fluid benchmark: 3D Tillotson water + ideal-gas bubble cloud, MFC-style grind time.

``run_bench(device, n=..., steps=..., precisions=("float32", "float64"), paths=(...), graph=True)`` returns a
dict: for each grid edge, precision and stage path the step time and grind time (ns per cell per equation
per RHS evaluation; equations = conserved PDEs advanced = 3 N + D + 1 = 10 for two materials in 3D: 2 alpha,
2 alpha rho, 2 alpha rho e, 3 momenta, E) three ways, timed in the same call:

* ``step_s`` / ``grind_ns``: the host clock, the path before issue 18: the eq. 22 reduction read on the host
  (one sync) every step, then the step;
* ``clock_step_s``: the device clock (kernels/fluid/clock.py), K = graph_steps steps per host read;
* ``graph_step_s`` (CUDA): the same K steps as one CUDA graph;

plus the table of every device array of the live solver with its bytes per cell (gpucav/fluid/memory.py),
the largest cube fitting ``memory_gb`` (80 GB), a memory-traffic model's effective bandwidth and its
fraction of the card's peak, the mixed-cell fraction, the per-kernel times of one step (CUDA, Warp's
activity timing) and a fused single-material ideal-gas MUSCL-minmod/HLLC/SSP-RK2 reference kernel
(kernels/fluid/reference.py) with the ratio.  Paths: "split" (per stage: ghost cells, one face-flux launch
per axis into one array per axis, one update launch doing divergence, stage combination, relaxation and
primitives), "split_lean" (one face-flux array shared by the axes and a summed right-hand side: fewer bytes
per cell, more traffic), "split_x" (only the x-face fluxes stored, the y and z faces evaluated in the update by
both neighbours, then a primitives launch: the fewest bytes of the stored-flux paths), "pencil" (split_x with
the last axis swept by one thread per segment of 16 cells, each of its faces evaluated once: in 2D every face
once) and "fused" (per stage: primitives, ghost cells, one launch doing everything with
each face evaluated twice).  ``rz``: steps per second of an r-z collapse on rz^2 cells, host clock vs device
clock vs CUDA graph (default 512 on CUDA).

Run: ``gpucav bench fluid --device cuda --arg n=256,512`` (or on CPU: ``--device cpu --arg n=8 --arg steps=2
--arg rz=16``).
"""
from __future__ import annotations

import time

import numpy as np
import warp as wp

from ..kernels.fluid import kernels_for
from ..materials import Eos, density_from_pressure
from .options import (AxisConfig, Boundary, BoundaryConfig, Ellipsoid, FluidConfig, Geometry, InitialConfig, Limiter,
                      MaterialConfig, RegionState, Riemann, TimeScheme)
from .memory import largest_cube, memory_table
from .solver import PATHS, FluidSolver

def _cloud_config(n: int) -> FluidConfig:
    L = 1e-3
    water = MaterialConfig(name="water")
    air = MaterialConfig(name="air", eos=Eos.IDEAL_GAS, gamma=1.4)
    b = BoundaryConfig(**{s: Boundary.EXTRAPOLATION for s in ("x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi")})
    return FluidConfig(geometry=Geometry.THREE_D, axes=(AxisConfig(0, L, n),) * 3, materials=(water, air), thinc=True,
                       riemann=Riemann.HLLC, limiter=Limiter.VAN_LEER, time_scheme=TimeScheme.SSP_RK2, boundaries=b)


def _cloud_interior(sv: FluidSolver, spacing: int = 16, radius: float = 4.0, width: float = 0.75) -> np.ndarray:
    """Gas spheres (10 kPa) on a lattice in water at 1 MPa, tanh interfaces: conserved q, slab by slab."""
    g, mats = sv.grid, sv.mats
    nx = g.cells[0]
    eps = sv.cfg.alpha_min
    rho_w = density_from_pressure(mats[0], 1.0e6)
    rho_g, p_g, p_w = 0.1189, 1.0e4, 1.0e6
    idx = (np.arange(nx) % spacing) - spacing / 2 + 0.5
    yy, xx = np.meshgrid(idx, idx, indexing="ij")
    q = np.empty((sv.nvar, nx, nx, nx), dtype=sv.np_real)
    for k in range(nx):
        d = np.sqrt(xx ** 2 + yy ** 2 + idx[k] ** 2) - radius
        f = 0.5 * (1 - np.tanh(d / width))
        ag = eps + (1 - 2 * eps) * f
        aw = 1 - ag
        p = p_w + (p_g - p_w) * f
        ew, eg = mats[0].energy(rho_w, p), mats[1].energy(rho_g, p)
        q[0, k], q[1, k] = aw, ag
        q[2, k], q[3, k] = aw * rho_w, ag * rho_g
        q[4, k], q[5, k] = aw * rho_w * ew, ag * rho_g * eg
        q[6:9, k] = 0.0
        q[9, k] = q[4, k] + q[5, k]
    return q


def _traffic_per_step(sv: FluidSolver) -> float:
    """Model of compulsory array traffic of one SSP-RK2 step [values per padded cell]: every kernel
    reads and writes each array it touches once (the stencil of primitives counts once: cache reuse)."""
    nv, npr, nm, d = sv.nvar, sv.nprim, sv.nmat, sv.dim
    if sv.fused:  # primitives (read q, write w) + fused stage (read w, q0, q1; write q_out)
        return 2 * ((nv + npr) + (npr + 3 * nv)) + (npr + 1)
    # split: per axis read w, write nv + 1 fluxes; update reads d (nv + 1) fluxes, alpha and p, q0, q1 and
    # writes q_out and w; the first stage also computes the primitives of the input state
    update = (nm + 1) + 2 * nv + nv + npr
    if sv.path in ("split_x", "pencil"):  # x fluxes (read w, write nv + 1); update reads them, w's stencil, q0, q1, writes
        # q_out; then the primitives of q_out (read nv, write npr)
        stage = (npr + nv + 1) + (nv + 1) + npr + 3 * nv + (nv + npr)
        return (nv + npr) + 2 * stage + (npr + 1)
    if sv.path == "split_lean":  # axes 0..d-2: read fluxes, alpha, p (and the sum after the first), write the sum
        stage = d * (npr + nv + 1) + (d - 1) * ((nv + 1) + (nm + 1) + nv) + (d - 2) * nv + (nv + 1) + nv + update
    else:
        stage = d * (npr + nv + 1) + d * (nv + 1) + update
    return (nv + npr) + 2 * stage + (npr + 1)  # primitives + two stages + dt reduction


def _time(fn, steps: int, device: str) -> float:
    fn()
    wp.synchronize_device(device)
    t0 = time.perf_counter()
    for _ in range(steps):
        fn()
    wp.synchronize_device(device)
    return (time.perf_counter() - t0) / steps


def _clock_runner(sv: FluidSolver, bufs: list, dt0: float, k: int, graph: bool):
    """One call = k device-clock steps (dt = dt0 through dt_max, no stop time inside), one host read at the end;
    ``graph``: the k steps as one CUDA graph (CUDA only), else k launches of every kernel."""
    def run():
        a, b, _n, _bad = sv.advance_on_clock(bufs[0], bufs[1], t=bufs[0].t, t_end=1.0, t_event=1.0, dt_max=dt0,
                                             tol=0.0, cfl=0.4, max_steps=k, graph_steps=k, graph=graph)
        bufs[0], bufs[1] = a, b
    return run


def _bench_precision(device: str, n: int, steps: int, precision: str, graph: bool, path: str = "split",
                     memory_gb: float = 80.0, peak_gbs: float | None = None, graph_steps: int = 16) -> dict:
    cfg = _cloud_config(n)
    sv = FluidSolver(cfg, precision=precision, device=device)
    sv.set_path(path)
    st = sv.state_from_interior(_cloud_interior(sv))
    other = sv.new_state()
    a = sv.primitives_numpy()["alpha"][1]
    mixed = float(np.mean((a > 1e-3) & (a < 1 - 1e-3)))
    dt0 = 0.2 * sv.max_dt(0.4)  # small fixed step: the cloud barely moves during the timing
    bufs = [st, other]

    def step_with_dt():  # the host-clock step: eq. 22 reduction read on the host (one sync), then the step
        sv.max_dt(0.4)
        sv.step(bufs[0], bufs[1], dt0)
        bufs.reverse()

    t_step = _time(step_with_dt, steps, device)
    cells = sv.grid.cell_count
    eqs = sv.nvar
    grind = 1e9 / (cells * eqs * 2)
    out = {"precision": precision, "path": sv.path, "cells": cells, "equations": eqs, "rhs_per_step": 2,
           "mixed_cell_fraction": mixed, "step_s": t_step, "grind_ns": t_step * grind}
    table = memory_table(sv, bufs)
    out["bytes_per_cell"] = table["bytes_per_cell"]
    out["bytes_per_interior_cell"] = table["bytes_per_interior_cell"]
    out["memory_table"] = [{k: r[k] for k in ("name", "shape", "dtype", "bytes_per_cell")} for r in table["rows"]
                           if r["grid"]]
    out["memory_table_all"] = table["rows"]
    out["memory_other_bytes"] = table["other_bytes"]
    # the arrays this issue removed, for the before / after comparison: two RK stage arrays (nvar values each)
    # on every path, and on the split path D - 1 more face-flux arrays (nvar + 1) than split_lean's one and its sum
    itemsize = np.dtype(sv.np_real).itemsize
    if sv.path in ("split", "fused"):
        out["bytes_per_cell_before_issue18"] = table["bytes_per_cell"] + 2 * sv.nvar * itemsize
    out[f"largest_cubic_grid_{memory_gb:g}GB"] = largest_cube(table["bytes_per_cell"], memory_gb * 1e9, sv.grid.halo)
    traffic = _traffic_per_step(sv) * np.dtype(sv.np_real).itemsize * float(np.prod(sv.grid.array_shape))
    out["model_bytes_per_step"] = traffic
    out["effective_bandwidth_GBs"] = traffic / t_step / 1e9
    k = max(1, int(graph_steps))
    t_clock = _time(_clock_runner(sv, bufs, dt0, k, False), max(1, steps // k), device) / k
    out["clock_step_s"] = t_clock
    out["clock_grind_ns"] = t_clock * grind
    out["clock_effective_bandwidth_GBs"] = traffic / t_clock / 1e9
    best = t_clock
    if graph and wp.get_device(device).is_cuda:
        t2 = _time(_clock_runner(sv, bufs, dt0, k, True), max(1, steps // k), device) / k
        out["graph_step_s"] = t2
        out["graph_grind_ns"] = t2 * grind
        out["graph_effective_bandwidth_GBs"] = traffic / t2 / 1e9
        best = min(best, t2)
    if peak_gbs:
        out["peak_bandwidth_GBs"] = float(peak_gbs)
        out["best_fraction_of_peak"] = traffic / best / 1e9 / float(peak_gbs)
    if wp.get_device(device).is_cuda:
        out["kernel_ms_per_step"] = _kernel_breakdown(step_with_dt, device)
    out["counters"] = sv.counter_values()
    return out


def _kernel_breakdown(step, device: str) -> dict:
    """GPU time of every kernel (summed over launches) during one step [ms], Warp activity timing."""
    wp.synchronize_device(device)
    wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
    step()
    wp.synchronize_device(device)
    acc: dict = {}
    for r in wp.timing_end():
        name = str(r.name)
        acc[name] = acc.get(name, 0.0) + float(r.elapsed)
    return dict(sorted(acc.items(), key=lambda kv: -kv[1]))


def _bench_reference(device: str, n: int, steps: int, precision: str) -> dict:
    """The fused single-material reference kernel on n^3 cells (its own arrays, freed on return)."""
    real = wp.float64 if precision == "float64" else wp.float32
    k = kernels_for(real)
    h = 2
    shape = (5, n + 2 * h, n + 2 * h, n + 2 * h)
    U = np.zeros(shape, dtype=np.float64 if precision == "float64" else np.float32)
    x = np.arange(n + 2 * h)
    r = 1.0 + 0.1 * np.sin(2 * np.pi * x / n)
    U[0] = r[None, None, :] * np.ones(shape[1:])
    U[4] = 1.0 / 0.4 * np.ones(shape[1:])
    bufs = [wp.array(U, dtype=real, device=device) for _ in range(3)]  # U^n, stage, U^{n+1} (rotated)
    dt_dx = real(0.2)
    gam = real(1.4)

    def step():
        u0, u1, u2 = bufs
        wp.launch(k.reference_stage, dim=(n, n, n), device=device, inputs=[u0, u0, real(0.0), real(1.0), dt_dx, gam, h],
                  outputs=[u1])
        wp.launch(k.reference_stage, dim=(n, n, n), device=device, inputs=[u0, u1, real(0.5), real(0.5), dt_dx, gam, h],
                  outputs=[u2])
        bufs[0], bufs[2] = u2, u0

    t = _time(step, steps, device)
    return {"reference_step_s": t, "reference_grind_ns": t / (n ** 3 * 5 * 2) * 1e9}


def _rz_config(n: int) -> FluidConfig:
    """r-z collapse of a 10 kPa air bubble (radius L/5) in 1 MPa Tillotson water, L = 1 mm, n x n cells,
    axis / wall / open sides (time-independent: the device clock applies)."""
    L = 1e-3
    water = MaterialConfig(name="water")
    air = MaterialConfig(name="air", eos=Eos.IDEAL_GAS, gamma=1.4)
    b = BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.EXTRAPOLATION, y_lo=Boundary.WALL,
                       y_hi=Boundary.EXTRAPOLATION)
    init = InitialConfig(background=RegionState(0, 1.0e6, None, (0.0, 0.0)),
                         bubbles=(Ellipsoid((0.0, 0.4 * L, 0.0), (0.2 * L,) * 3, RegionState(1, 1.0e4, 0.1189, (0.0, 0.0)),
                                            smoothing=1.0),))
    return FluidConfig(geometry=Geometry.AXISYMMETRIC, axes=(AxisConfig(0, L, n), AxisConfig(0, L, n)),
                       materials=(water, air), thinc=True, boundaries=b, initial=init)


def _bench_rz(device: str, n: int, steps: int, precision: str, graph_steps: int, path: str | None) -> dict:
    """Steps per second of an n^2 r-z run: host clock (one sync per step), device clock in runs of graph_steps
    steps without and (CUDA) with a CUDA graph."""
    sv = FluidSolver(_rz_config(n), precision=precision, device=device)
    if path is not None:
        sv.set_path(path)
    bufs = [sv.initial_state(), sv.new_state()]
    k = max(1, int(graph_steps))

    def host_step():
        sv.step(bufs[0], bufs[1], sv.max_dt(0.4))
        bufs.reverse()

    def clock_run(graph):
        def run():
            a, b, _n, _bad = sv.advance_on_clock(bufs[0], bufs[1], t=bufs[0].t, t_end=1.0, t_event=1.0,
                                                 dt_max=float("inf"), tol=0.0, cfl=0.4, max_steps=k, graph_steps=k,
                                                 graph=graph)
            bufs[0], bufs[1] = a, b
        return run

    runs = max(1, steps // k)
    out = {"grid": f"{n}^2 r-z", "precision": precision, "path": sv.path, "graph_steps": k,
           "host_clock_steps_per_s": 1.0 / _time(host_step, steps, device),
           "device_clock_steps_per_s": k / _time(clock_run(False), runs, device)}
    if wp.get_device(device).is_cuda:
        out["graph_steps_per_s"] = k / _time(clock_run(True), runs, device)
    return out


#: peak memory bandwidth [GB/s] by device name (vendor figures), for the fraction of peak
PEAK_GBS = {"H100 80GB HBM3": 3350.0, "H100 PCIe": 2000.0, "H200": 4800.0}


def _peak_for(name: str) -> float | None:
    for key, v in PEAK_GBS.items():
        if key in name:
            return v
    return None


def _ints(v) -> tuple[int, ...]:
    if isinstance(v, (list, tuple)):
        return tuple(int(x) for x in v)
    if isinstance(v, str):
        return tuple(int(x) for x in v.split(",") if x.strip())
    return (int(v),)


def run_bench(device, n=64, steps: int = 10, precisions=("float32", "float64"), graph: bool = True,
              paths=("split", "split_lean", "split_x", "pencil", "fused"), memory_gb: float = 80.0, peak_gbs: float | None = None,
              graph_steps: int = 16, rz=None, rz_steps: int = 200, rz_paths=None, table: bool = False) -> dict:
    """Benchmark on ``device`` (gpucav.device.Device or a Warp device string); see the module docstring.

    ``n``: one cube edge or several ("256,512"); ``paths``: "split" (per-axis face fluxes, then one update
    launch per stage), "split_lean" (one face-flux buffer for all axes), "split_x" (stored x-face fluxes only),
    "pencil" (split_x with the last axis's faces evaluated once per segment) and/or "fused" (one launch per
    stage);
    ``memory_gb``: the memory the largest cube must fit; ``peak_gbs``: the card's peak bandwidth (default
    from the device name, PEAK_GBS); ``graph_steps``: K, device-clock steps per host read / CUDA graph;
    ``rz``: edge of the r-z step-rate run (default 512 on CUDA, none on the CPU; 0: none), ``rz_paths`` its
    paths (default: the device's default path only); ``table``: the full
    array table in each result (else the grid arrays only).
    """
    dev = device.warp if hasattr(device, "warp") else str(device)
    if isinstance(precisions, str):
        precisions = tuple(p.strip() for p in precisions.split(","))
    if isinstance(paths, str):
        paths = tuple(p.strip() for p in paths.split(","))
    bad = [p for p in paths if p not in PATHS]
    if bad:
        raise ValueError(f"bench fluid: paths must be among {', '.join(PATHS)}, got {bad}")
    name = wp.get_device(dev).name
    peak = peak_gbs if peak_gbs is not None else _peak_for(name)
    res = {"device": name, "grids": [f"{e}^3" for e in _ints(n)], "steps": steps, "graph_steps": graph_steps,
           "peak_bandwidth_GBs": peak,
           "definition": "grind_ns = step time / (cells x equations x RHS evaluations per step); step_s: host "
                         "clock (eq. 22 read on the host every step, the path before issue 18); clock_step_s: "
                         "device clock, K steps per host read; graph_step_s: the K steps as one CUDA graph",
           "results": []}
    for e in _ints(n):
        for p in precisions:
            ref = _bench_reference(dev, e, steps, p)  # once per grid and precision, before the solvers
            for path in paths:
                r = _bench_precision(dev, e, steps, p, graph, path, memory_gb, peak, graph_steps)
                r.update(ref)
                r["ratio_to_reference"] = r["grind_ns"] / r["reference_grind_ns"]
                res["results"].append(r)
    if not table:
        for r in res["results"]:
            r.pop("memory_table_all", None)
    rz_n = (512 if wp.get_device(dev).is_cuda else 0) if rz is None else int(rz)
    if rz_n > 0:
        if isinstance(rz_paths, str):
            rz_paths = tuple(p.strip() for p in rz_paths.split(","))
        res["rz"] = [_bench_rz(dev, rz_n, rz_steps, p, graph_steps, path) for p in precisions
                     for path in (rz_paths or (None,))]
    return res
