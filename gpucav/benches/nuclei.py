"""Nuclei benchmark: nuclei-steps per second and the coupled step against the fluid alone.

``run_bench(device, nuclei=(10**4, 10**5, 10**6, 10**7), n=256, steps=5, precision="float32",
kernel_width=1.0)``: a uniform n^3 water grid (far field all round), nuclei uniform in the central half
of the box, log-normal R0 (median 0.2 dx), released from equilibrium at 3 bar into 1 bar so that they
grow and collapse in the timed window; sigma = kernel_width * max(dx, R) (1.0: the verification stencil
+-3 cells).  For each count: the fluid-only step [s], the coupled step (fluid with the source hook +
sample + step + deposit) [s], nuclei-steps/s of sample + step + deposit, the extra cost in fluid-only
steps, collapses and sub-step cap hits in the window.

Run: ``python -m gpucav.cli bench nuclei --device cuda --arg n=256 --arg nuclei=[10000,100000,1000000,10000000]``
(CPU smoke: ``--device cpu --arg n=16 --arg nuclei=[100] --arg steps=2``).
"""
from __future__ import annotations

import time

import numpy as np
import warp as wp

from ..config import Case, LiquidConfig, Precision
from ..fluid.adapter import make_module as make_fluid
from ..fluid.options import AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig, MaterialConfig, RegionState
from ..nuclei.adapter import make_module as make_nuclei
from ..nuclei.options import NucleiConfig, SeedRegion, SizeConfig


def bench_case(n: int, count: int, precision: str, kernel_width: float) -> Case:
    L = 1e-3 * n / 64
    dx = L / n
    ax = AxisConfig(0.0, L, n)
    ff = Boundary.FAR_FIELD
    fluid = FluidConfig(geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),), axes=(ax, ax, ax),
                        boundaries=BoundaryConfig(x_lo=ff, x_hi=ff, y_lo=ff, y_hi=ff, z_lo=ff, z_hi=ff),
                        initial=InitialConfig(background=RegionState(0, 1.0e5)))
    region = SeedRegion(lo=(0.25 * L,) * 3, hi=(0.75 * L,) * 3, count=count,
                        size=SizeConfig(R_median=0.2 * dx, ln_sigma=0.5, R_min=0.02 * dx, R_max=dx))
    nuclei = NucleiConfig(regions=(region,), equilibrium_pressure=3.0e5, kernel_width=kernel_width, max_stencil=4)
    return Case(name="bench_nuclei", precision=Precision(precision), liquid=LiquidConfig(), fluid=fluid, nuclei=nuclei)


def _sync(dev):
    wp.synchronize_device(dev)


def run_bench(device, nuclei=(10**4, 10**5, 10**6, 10**7), n: int = 256, steps: int = 5,
              precision: str = "float32", kernel_width: float = 1.0) -> dict:
    dev = device.warp if hasattr(device, "warp") else str(device)
    counts = [int(nuclei)] if np.ndim(nuclei) == 0 else [int(c) for c in nuclei]
    out = {"device": wp.get_device(dev).name, "grid": f"{n}^3", "precision": precision,
           "kernel_width": kernel_width, "rows": []}
    for count in counts:
        case = bench_case(n, count, precision, kernel_width)
        fl = make_fluid(case, device)
        nu = make_nuclei(case, device)
        dt = 0.5 * fl.max_dt(0.0)
        fl.step(0.0, dt)  # compile / warm the fluid-only path
        _sync(dev)
        t0 = time.perf_counter()
        for i in range(steps):
            fl.step(i * dt, dt)
        _sync(dev)
        t_fluid = (time.perf_counter() - t0) / steps
        t, tn = 0.0, 0.0
        for i in range(steps + 1):  # the first coupled step compiles the nuclei kernels: not timed
            _sync(dev)
            a = time.perf_counter()
            fl.step(t, dt)
            _sync(dev)
            b = time.perf_counter()
            nu.sample_fluid(fl)
            nu.step(t, dt)
            nu.deposit(fl)
            _sync(dev)
            c = time.perf_counter()
            if i == 0:
                t_fl_src = 0.0
                tn = 0.0
            else:
                t_fl_src += b - a
                tn += c - b
            t += dt
        tn /= steps
        t_fl_src /= steps
        row = {"nuclei": count, "fluid_step_s": t_fluid, "coupled_step_s": t_fl_src + tn,
               "nuclei_part_s": tn, "nuclei_steps_per_s": count / tn if tn > 0 else float("nan"),
               "extra_fluid_steps": (t_fl_src + tn - t_fluid) / t_fluid,
               "collapses": float(nu.solver.ext.numpy()[:, 5].sum()), "cap_hits": nu.cap_hits}
        out["rows"].append(row)
        del fl, nu
    return out


__all__ = ["run_bench", "bench_case"]
