"""Fluid benchmark: 3D Tillotson water + ideal-gas bubble cloud, MFC-style grind time.

``run_bench(device, n=..., steps=..., precisions=("float32", "float64"), graph=True)`` returns a dict:
for each precision the step time, grind time (ns per cell per equation per RHS evaluation; equations =
conserved PDEs advanced = 3 N + D + 1 = 10 for two materials in 3D: 2 alpha, 2 alpha rho, 2 alpha rho e,
3 momenta, E), bytes per cell of all device arrays, the largest cubic grid fitting in 80 GB, a
memory-traffic model's effective bandwidth, the mixed-cell fraction, and the same numbers for a fused
single-material ideal-gas MUSCL-minmod/HLLC/SSP-RK2 reference kernel (kernels/fluid/reference.py) with
the ratio.  The timed step is the whole SSP-RK2 step plus the eq. 22 dt reduction (its one host sync).  Two paths:
"split" (per stage: ghost cells, one face-flux launch per axis, one update launch doing divergence, stage
combination, relaxation and primitives) and "fused" (per stage: primitives, ghost cells, one launch doing
everything with each face evaluated twice).  With ``graph`` on CUDA the step is also captured in a CUDA
graph and replayed (dt fixed inside the graph) and timed separately; on CUDA the time of every kernel of
one step is listed as well (Warp's activity timing).

Run: ``gpucav bench fluid --device cuda --arg n=256`` (or on CPU: ``--device cpu --arg n=16 --arg steps=2``).
"""
from __future__ import annotations

import time

import numpy as np
import warp as wp

from ..materials import Eos, density_from_pressure
from .options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, Limiter, MaterialConfig, Riemann,
                      TimeScheme)
from .solver import FluidSolver

GB80 = 80e9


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


def _bytes_per_cell(sv: FluidSolver) -> float:
    arrays = [sv.w, *sv.stages] + ([] if sv.fused else list(sv.fluxes))
    per = sum(a.size for a in arrays) + 2 * sv.nvar * int(np.prod(sv.grid.array_shape))  # + state in/out
    return per * np.dtype(sv.np_real).itemsize / float(np.prod(sv.grid.array_shape))


def _traffic_per_step(sv: FluidSolver) -> float:
    """Model of compulsory array traffic of one SSP-RK2 step [values per padded cell]: every kernel
    reads and writes each array it touches once (the stencil of primitives counts once: cache reuse)."""
    nv, npr, nm, d = sv.nvar, sv.nprim, sv.nmat, sv.dim
    if sv.fused:  # primitives (read q, write w) + fused stage (read w, q0, q1; write q_out)
        return 2 * ((nv + npr) + (npr + 3 * nv)) + (npr + 1)
    # split: per axis read w, write nv + 1 fluxes; update reads d (nv + 1) fluxes, alpha and p, q0, q1 and
    # writes q_out and w; the first stage also computes the primitives of the input state
    stage = d * (npr + nv + 1) + d * (nv + 1) + (nm + 1) + 2 * nv + nv + npr
    return (nv + npr) + 2 * stage + (npr + 1)  # primitives + two stages + dt reduction


def _time(fn, steps: int, device: str) -> float:
    fn()
    wp.synchronize_device(device)
    t0 = time.perf_counter()
    for _ in range(steps):
        fn()
    wp.synchronize_device(device)
    return (time.perf_counter() - t0) / steps


def _bench_precision(device: str, n: int, steps: int, precision: str, graph: bool, fused: bool = True) -> dict:
    cfg = _cloud_config(n)
    sv = FluidSolver(cfg, precision=precision, device=device)
    sv.use_fused = fused
    st = sv.state_from_interior(_cloud_interior(sv))
    other = sv.new_state()
    a = sv.primitives_numpy()["alpha"][1]
    mixed = float(np.mean((a > 1e-3) & (a < 1 - 1e-3)))
    dt0 = 0.2 * sv.max_dt(0.4)  # small fixed step: the cloud barely moves during the timing
    bufs = [st, other]

    def step_with_dt():
        sv.max_dt(0.4)
        sv.step(bufs[0], bufs[1], dt0)
        bufs.reverse()

    t_step = _time(step_with_dt, steps, device)
    cells = sv.grid.cell_count
    eqs = sv.nvar
    out = {"precision": precision, "cells": cells, "equations": eqs, "rhs_per_step": 2, "mixed_cell_fraction": mixed,
           "step_s": t_step, "grind_ns": t_step / (cells * eqs * 2) * 1e9}
    out["bytes_per_cell"] = _bytes_per_cell(sv)
    out["largest_cubic_grid_80GB"] = int((GB80 / out["bytes_per_cell"]) ** (1 / 3)) - 4
    traffic = _traffic_per_step(sv) * np.dtype(sv.np_real).itemsize * float(np.prod(sv.grid.array_shape))
    out["model_bytes_per_step"] = traffic
    out["effective_bandwidth_GBs"] = traffic / t_step / 1e9
    if graph and wp.get_device(device).is_cuda:
        s0, s1 = bufs
        with wp.ScopedCapture(device=device) as cap:
            sv.step(s0, s1, dt0)
            sv.step(s1, s0, dt0)
        t2 = _time(lambda: wp.capture_launch(cap.graph), steps, device) / 2
        out["graph_step_s"] = t2
        out["graph_grind_ns"] = t2 / (cells * eqs * 2) * 1e9
        out["graph_effective_bandwidth_GBs"] = traffic / t2 / 1e9
    if wp.get_device(device).is_cuda:
        out["kernel_ms_per_step"] = _kernel_breakdown(step_with_dt, device)
    out.update(_bench_reference(device, n, steps, precision, sv))
    out["ratio_to_reference"] = out["grind_ns"] / out["reference_grind_ns"]
    out["counters"] = sv.counter_values()
    out["path"] = "fused" if sv.fused else "split"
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


def _bench_reference(device: str, n: int, steps: int, precision: str, sv: FluidSolver) -> dict:
    k, real = sv.k, sv.real
    h = 2
    shape = (5, n + 2 * h, n + 2 * h, n + 2 * h)
    U = np.zeros(shape, dtype=sv.np_real)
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


def run_bench(device, n: int = 64, steps: int = 10, precisions=("float32", "float64"), graph: bool = True,
              paths=("split", "fused")) -> dict:
    """Benchmark on ``device`` (gpucav.device.Device or a Warp device string); see the module docstring.

    ``paths``: "split" (per-axis face fluxes, then one update launch per stage) and/or "fused" (one launch
    per stage).
    """
    dev = device.warp if hasattr(device, "warp") else str(device)
    if isinstance(precisions, str):
        precisions = tuple(p.strip() for p in precisions.split(","))
    if isinstance(paths, str):
        paths = tuple(p.strip() for p in paths.split(","))
    bad = [p for p in paths if p not in ("split", "fused")]
    if bad:
        raise ValueError(f"bench fluid: paths must be 'split' and/or 'fused', got {bad}")
    res = {"device": wp.get_device(dev).name, "grid": f"{n}^3", "steps": steps,
           "definition": "grind_ns = step time / (cells x equations x RHS evaluations per step)",
           "results": [_bench_precision(dev, n, steps, p, graph, path == "fused") for p in precisions for path in paths]}
    return res
