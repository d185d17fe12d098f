"""Nuclei benchmark: nuclei-steps per second and the coupled step against the fluid alone (issue 11, Performance).

``run_bench(device, nuclei=(10**4, 10**5, 10**6, 10**7), n=256, steps=10, precision="float32",
kernel_width=1.0, R_median=0.3e-6, ln_sigma=0.5, p_eq=1.0e6, near_kernels=True)`` (near_kernels=False: the
full-grid source kernel, NucleiSolver.near_kernels, for an A/B timing).

Set-up (``bench_case``): an n^3 water grid of dx = 15.625 um (L = n dx: 4 mm at n = 256; the same dx at every n,
so a count N on n^3 has the per-cell density of N (256 / n)^3 on 256^3), far field all round at 1 bar, time.cfl
0.3 (the case is validated: 3D needs 3 x cfl <= 1).  The nuclei are uniform in the central half of the box,
log-normal R0 (median ``R_median`` = 0.3 um = 0.019 dx, ln sigma 0.5, clipped to [R_median / 4, 4 R_median]), in
equilibrium with ``p_eq`` = 10 bar at R0 and released into the 1 bar liquid (the Fig. 2 set-up of
nuclei_single_bubble, scaled down): each grows (R_max / R0 up to ~2, so R_max <= 2.4 um = 0.15 dx: sub-grid at
the verification stencil sigma = kernel_width x max(dx, R) = dx, +-3 cells) and collapses back, the median
nucleus after ~70 ns.  Mean void fraction at release: 1.3e-6 (10^4) .. 1.3e-3 (10^7 on 256^3: 4.8 nuclei per cell).

Stepping: as a run (gpucav.simulation): the nuclei are coupled (source hook) before the first step and every step
takes dt = min(fluid CFL step, nuclei.max_dt) (the coupled limit of nuclei.step_limit 'grid': the Gershgorin bound
of the lagged liquid feedback and the void change per step), then fluid step -> sample -> nuclei step -> deposit.
Untimed lead-in steps (the first compiles the kernels) bring the flow to ``steps`` / 2 steps before the first
collapse (first minimum of R after its largest maximum) of the isolated median nucleus (the Keller-Miksis ODE of
gpucav.bubble), so that the timed window of ``steps`` steps holds the collapse of a few percent of the nuclei
(``collapsed_fraction``, the nuclei whose collapse record -- kernels/nuclei/dynamics.py, ext column 2 -- falls in
the window; the issue asks >= 1 %: ``collapse_target_met``).

Per count: ``fluid_step_s`` -- the same case with nuclei off (its own fluid, no source hook; dt from the fluid's
CFL read each step as a run does); ``coupled_step_s`` -- dt (both limits) + fluid step with the source hook +
sample + step + deposit; ``nuclei_part_s`` (sample + step + deposit) and ``nuclei_steps_per_s`` = count /
nuclei_part_s; ``extra_fluid_steps`` = (coupled - fluid) / fluid (target at 10^6 on one H100: <= 1);
``collapsed_fraction``, ``minimum_fraction`` (any minimum of R in the window), ``collapse_R_max_over_R_min``
(median over the window's collapses), ``substeps_mean`` / ``substeps_max`` (Dormand-Prince tries per nucleus and
flow step in the window), ``cap_hits``, the window's dt and which limit set it, the void fraction (mean and max of
the deposited field) at the end.  Each row is also printed to stderr as soon as it is done; a count that blows
up gets a row {nuclei, error} and the other counts still run.

Run: ``python -m gpucav.cli bench nuclei --device cuda --arg n=256 --arg nuclei=[10000,100000,1000000,10000000]``
(CPU smoke: ``--device cpu --arg n=16 --arg nuclei=[100] --arg steps=4``).
"""
from __future__ import annotations

import dataclasses
import json
import math
import sys
import time

import numpy as np
import warp as wp

from ..bubble import BubbleParams, keller_herring_accel
from ..contracts import BlowUp
from ..config import Case, LiquidConfig, OutputConfig, Precision, TimeConfig
from ..fluid.adapter import make_module as make_fluid
from ..fluid.options import AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig, MaterialConfig, RegionState
from ..nuclei.adapter import make_module as make_nuclei
from ..nuclei.options import NucleiConfig, SeedRegion, SizeConfig

DX = 1e-3 / 64  # cell size at every n [m]
P_LIQUID = 1.0e5  # liquid (background and far field) pressure [Pa]


def bench_case(n: int, count: int, precision: str = "float32", kernel_width: float = 1.0, R_median: float = 0.3e-6,
               ln_sigma: float = 0.5, p_eq: float = 1.0e6) -> Case:
    L = DX * n
    ax = AxisConfig(0.0, L, n)
    ff = Boundary.FAR_FIELD
    fluid = FluidConfig(geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),), axes=(ax, ax, ax),
                        boundaries=BoundaryConfig(x_lo=ff, x_hi=ff, y_lo=ff, y_hi=ff, z_lo=ff, z_hi=ff),
                        initial=InitialConfig(background=RegionState(0, P_LIQUID)))
    region = SeedRegion(lo=(0.25 * L,) * 3, hi=(0.75 * L,) * 3, count=count,
                        size=SizeConfig(R_median=R_median, ln_sigma=ln_sigma, R_min=0.25 * R_median, R_max=4.0 * R_median))
    nuclei = NucleiConfig(regions=(region,), equilibrium_pressure=p_eq, kernel_width=kernel_width, max_stencil=4)
    return Case(name="bench_nuclei", precision=Precision(precision), liquid=LiquidConfig(), fluid=fluid, nuclei=nuclei,
                time=TimeConfig(t_end=1e-6, cfl=0.3),
                output=OutputConfig(samples=1, checkpoints=0, plots=False)).checked()


def advance_coupled(fl, nu, t: float) -> float:
    """One coupled step in the run loop's order (gpucav.simulation): dt = min(fluid CFL, nuclei.max_dt), fluid
    step, then the nuclei's sample / step / deposit; returns dt."""
    dt = min(fl.max_dt(t), nu.max_dt(t))
    fl.step(t, dt)
    nu.sample_fluid(fl)
    nu.step(t, dt)
    nu.deposit(fl)
    return dt


def isolated_collapse_time(case: Case, R0: float) -> float:
    """First minimum of R after its largest maximum of the isolated nucleus R0 released from nuclei.equilibrium_pressure
    into the liquid's pressure (gpucav.bubble's Keller-Miksis ODE, the nuclei kernels' model) [s]."""
    from scipy.integrate import solve_ivp  # noqa: PLC0415  (lazy: scipy only for this estimate)

    lq, nc = case.liquid, case.nuclei
    pg0 = nc.equilibrium_pressure + 2.0 * lq.surface_tension / R0 - lq.vapor_pressure
    prm = BubbleParams(R0, pg0, nc.polytropic_k, lq.vapor_pressure, lq.surface_tension, lq.viscosity, lq.density,
                       lq.sound_speed, 1.0, 1.0, 1.0)

    def f(t, y):
        return [y[1], keller_herring_accel(y[0], y[1], P_LIQUID, prm, dp_enc_dt=0.0)]

    def turn(t, y):
        return y[1]

    sol = solve_ivp(f, (0.0, 1e-4), [R0, 0.0], method="Radau", rtol=1e-8, atol=[1e-15, 1e-9], events=turn)
    te = [t for t in sol.t_events[0] if t > 0.0]
    return float(te[1]) if len(te) > 1 else math.nan


def _sync(dev):
    wp.synchronize_device(dev)


def _fluid_only(case: Case, device, dev, steps: int) -> float:
    """Seconds per step of the same case with nuclei off (dt read from the fluid's CFL each step)."""
    fl = make_fluid(dataclasses.replace(case, nuclei=None), device)
    t = 0.0
    for i in range(steps + 1):  # the first step compiles / warms: not timed
        if i == 1:
            _sync(dev)
            t0 = time.perf_counter()
        dt = fl.max_dt(t)
        fl.step(t, dt)
        t += dt
    _sync(dev)
    out = (time.perf_counter() - t0) / steps
    del fl
    return out


def run_bench(device, nuclei=(10**4, 10**5, 10**6, 10**7), n: int = 256, steps: int = 10,
              precision: str = "float32", kernel_width: float = 1.0, R_median: float = 0.3e-6, ln_sigma: float = 0.5,
              p_eq: float = 1.0e6, near_kernels: bool = True) -> dict:
    dev = device.warp if hasattr(device, "warp") else str(device)
    counts = [int(nuclei)] if np.ndim(nuclei) == 0 else [int(c) for c in nuclei]
    steps = max(int(steps), 1)
    case0 = bench_case(n, max(counts[0], 1), precision, kernel_width, R_median, ln_sigma, p_eq)
    t_collapse = isolated_collapse_time(case0, R_median)
    out = {"device": wp.get_device(dev).name, "grid": f"{n}^3", "dx_m": DX, "precision": precision,
           "kernel_width": kernel_width, "stencil": "sigma = kernel_width x max(dx, R), +-ceil(3 sigma / dx) cells",
           "R_median_m": R_median, "ln_sigma": ln_sigma, "p_eq_Pa": p_eq, "p_liquid_Pa": P_LIQUID, "steps": steps,
           "near_kernels": bool(near_kernels), "isolated_median_collapse_s": t_collapse, "rows": []}
    t_fluid = _fluid_only(case0, device, dev, steps)  # independent of the count
    for count in counts:
        try:
            row = _one_count(device, dev, n, count, steps, precision, kernel_width, R_median, ln_sigma, p_eq,
                             t_collapse, t_fluid, near_kernels)
        except BlowUp as e:  # keep the other counts' rows (the bench's purpose is the table)
            row = {"nuclei": count, "error": str(e)}
        out["rows"].append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    return out


def _one_count(device, dev, n, count, steps, precision, kernel_width, R_median, ln_sigma, p_eq, t_collapse,
               t_fluid, near_kernels=True) -> dict:
    case = bench_case(n, count, precision, kernel_width, R_median, ln_sigma, p_eq)
    fl = make_fluid(case, device)
    nu = make_nuclei(case, device)
    nu.couple(fl)  # as build_simulation: the source hook is in place before the first step
    s = nu.solver
    s.near_kernels = bool(near_kernels)  # False: the full-grid source kernel (the A/B baseline)
    t = 0.0
    lead = 0

    def coupled_step(t):
        lim = nu.max_dt(t)  # the coupled limit (nuclei.step_limit), as the run loop takes it
        dt = min(fl.max_dt(t), lim)
        fl.step(t, dt)
        return dt, lim

    # lead-in (untimed; the first step compiles): up to steps / 2 steps before the isolated median collapse
    dt = min(fl.max_dt(t), nu.max_dt(t))
    while lead == 0 or t + 0.5 * steps * dt < t_collapse:
        dt = advance_coupled(fl, nu, t)
        t += dt
        lead += 1
    ext0 = s.ext.numpy()[: s.used].copy()
    t_w0, caps0 = t, nu.cap_hits
    t_fl_src = tn = 0.0
    sub_sum, sub_max, dts, lims = 0.0, 0, [], []
    for _ in range(steps):
        _sync(dev)
        a = time.perf_counter()
        dt, lim = coupled_step(t)
        _sync(dev)
        b = time.perf_counter()
        nu.sample_fluid(fl)
        nu.step(t, dt)
        nu.deposit(fl)
        _sync(dev)
        c = time.perf_counter()
        t_fl_src += b - a
        tn += c - b
        t += dt
        dts.append(dt)
        lims.append(lim)
        sub = s.substeps.numpy()[: s.used][s.active.numpy()[: s.used] != 0]  # (outside the timed parts)
        sub_sum += float(sub.sum())
        sub_max = max(sub_max, int(sub.max()) if len(sub) else 0)
    tn /= steps
    t_fl_src /= steps
    ext = s.ext.numpy()[: s.used]
    act = s.active.numpy()[: s.used] != 0
    m = max(int(act.sum()), 1)
    collapsed = act & (ext[:, 4] != 0) & (ext[:, 2] > t_w0) & (ext[:, 2] <= t * (1 + 1e-12))
    minima = act & (ext[:, 5] > ext0[:, 5])
    field = s.field.numpy()[0]
    row = {"nuclei": count, "fluid_step_s": t_fluid, "coupled_step_s": t_fl_src + tn,
           "fluid_with_sources_s": t_fl_src, "nuclei_part_s": tn,
           "nuclei_steps_per_s": count / tn if tn > 0 else math.nan,
           "extra_fluid_steps": (t_fl_src + tn - t_fluid) / t_fluid,
           "lead_in_steps": lead, "window_s": [t_w0, t], "dt_s": [min(dts), max(dts)],
           "nuclei_limit_s": [min(lims), max(lims)],
           "dt_set_by_nuclei": sum(d >= x for d, x in zip(dts, lims)) / steps,
           "collapsed_fraction": float(collapsed.sum()) / m, "collapse_target_met": bool(collapsed.sum() >= 0.01 * m),
           "minimum_fraction": float(minima.sum()) / m,
           "collapse_R_max_over_R_min": float(np.median(ext[collapsed, 1] / ext[collapsed, 3])) if collapsed.any()
           else math.nan,
           "substeps_mean": sub_sum / (steps * m), "substeps_max": sub_max,
           "cap_hits": nu.cap_hits - caps0, "void_fraction_mean": float(field.mean()),
           "void_fraction_max": float(field.max())}
    if count == 10**6:
        row["target_met"] = bool(row["extra_fluid_steps"] <= 1.0)
    del fl, nu, s
    return row


__all__ = ["run_bench", "bench_case", "isolated_collapse_time"]
