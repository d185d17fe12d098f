"""Particle benchmark: what the rigid-particle coupling costs the fluid step (``gpucav bench particles``).

The bubble-particle set-up of Figs. 21-26 on a uniform n^3 box of side 104 um (R0 = 10 um air at 1 MPa in
Tillotson water at 0.1 MPa, centred 25 um above the wall; a 13 um cube on the wall with its near face 5 um
from the bubble; n = 128 gives 16 cells across the cube, the issue's GPU resolution).  Three timings of the
loop's steps, after an untimed warm-up step of each (compilation), device synchronised:

* ``fluid``: the case without particles.  No body means no source hook: the fluid runs its own path
  (split on the CPU and on CUDA), which is the issue's "no body: grind time within 5 %" requirement;
  ``no_body_hook_installed`` says whether a hook was found anyway (it must be False);
* ``fluid_with_hook``: the same fluid step with the cube's Brinkman forcing installed (one extra launch per
  Runge-Kutta stage over every cell, the extra right-hand side array, and on the CPU the split path
  instead of the fused one);
* ``coupled``: that fluid step plus the particle step (probe sampling kernel, host traction integration,
  contact sub-steps, body table upload).

Each is the median over ``steps`` interleaved repetitions.  Grind time = step time / (cells x equations x 2
right-hand sides), as in ``gpucav bench fluid``.

Run: ``gpucav bench particles --device cuda --arg n=128`` (CPU smoke: ``--device cpu --arg n=16 --arg steps=2``).
"""
from __future__ import annotations

import math
import time

import numpy as np
import warp as wp

from ..config import Case, DriveKind, DrivingPressure, LiquidConfig, Precision
from ..fluid.adapter import make_module as make_fluid
from ..fluid.options import (AxisConfig, Boundary, BoundaryConfig, Ellipsoid, FluidConfig, Geometry, InitialConfig,
                             MaterialConfig, RegionState)
from ..materials import Eos
from ..particles.adapter import make_module as make_particles
from ..particles.options import BodyConfig, ParticlesConfig, Shape

L = 104e-6  # box side [m]
EDGE = 13e-6


def bench_case(n: int, precision: str, with_body: bool) -> Case:
    ff, wall = Boundary.FAR_FIELD, Boundary.WALL
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, thinc=True,
        materials=(MaterialConfig(name="water"), MaterialConfig(name="air", eos=Eos.IDEAL_GAS, gamma=1.4)),
        axes=(AxisConfig(-0.5 * L, 0.5 * L, n), AxisConfig(-0.5 * L, 0.5 * L, n), AxisConfig(0.0, L, n)),
        boundaries=BoundaryConfig(x_lo=ff, x_hi=ff, y_lo=ff, y_hi=ff, z_lo=wall, z_hi=ff),
        initial=InitialConfig(background=RegionState(0, 1.0e5),
                              bubbles=(Ellipsoid((-15e-6, 0.0, 25e-6), (10e-6,) * 3, RegionState(1, 1.0e6, 11.89)),)))
    particles = ParticlesConfig(bodies=(BodyConfig(shape=Shape.CUBE, size=EDGE, position=(0.5 * EDGE, 0.0, 0.5 * EDGE)),))
    return Case(name="bench_particles", precision=Precision(precision), liquid=LiquidConfig(), fluid=fluid,
                driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=1.0e5),
                particles=particles if with_body else None)


def _once(fn, dev: str) -> float:
    wp.synchronize_device(dev)
    t0 = time.perf_counter()
    fn()
    wp.synchronize_device(dev)
    return time.perf_counter() - t0


def run_bench(device, n: int = 128, steps: int = 5, precision: str = "float32") -> dict:
    """The three timings interleaved step by step (fluid, fluid with hook, coupled, repeated ``steps`` times) and
    the median of each kept, so that a machine whose load drifts during the run biases none of them."""
    dev = device.warp if hasattr(device, "warp") else str(device)
    out = {"device": wp.get_device(dev).name, "grid": f"{n}^3", "precision": precision,
           "cells_across_cube": EDGE / (L / n), "steps": steps}
    fa = make_fluid(bench_case(n, precision, with_body=False), device)
    out["no_body_hook_installed"] = fa.solver.source is not None
    out["fluid_path_no_body"] = "fused" if fa.solver.fused else "split"
    case = bench_case(n, precision, with_body=True)
    fb = make_fluid(case, device)
    pm = make_particles(case, device)
    pm.couple(fb.solver)
    out["fluid_path_with_hook"] = "fused" if fb.solver.fused else "split"
    dt = 0.5 * min(fa.max_dt(0.0), fb.max_dt(0.0), pm.max_dt(0.0))
    clock = {"a": 0.0, "b": 0.0}

    def fluid_only():
        fa.step(clock["a"], dt)
        clock["a"] += dt

    def with_hook():
        fb.step(clock["b"], dt)
        clock["b"] += dt

    def coupled():
        with_hook()
        pm.step(clock["b"] - dt, dt)

    for fn in (fluid_only, with_hook, coupled):  # warm-up: compiles every kernel
        _once(fn, dev)
    runs = {"fluid": [], "hook": [], "coupled": []}
    for _ in range(steps):
        runs["fluid"].append(_once(fluid_only, dev))
        runs["hook"].append(_once(with_hook, dev))
        runs["coupled"].append(_once(coupled, dev))
    t_fluid, t_hook, t_coupled = (float(np.median(runs[k])) for k in ("fluid", "hook", "coupled"))
    cells, eqs = fa.solver.grid.cell_count, fa.solver.nvar
    grind = 1e9 / (cells * eqs * 2)
    out.update({
        "cells": cells, "equations": eqs,
        "fluid_step_s": t_fluid, "fluid_with_hook_step_s": t_hook, "coupled_step_s": t_coupled,
        "grind_ns_fluid": t_fluid * grind, "grind_ns_fluid_with_hook": t_hook * grind,
        "grind_ns_coupled": t_coupled * grind,
        "hook_overhead_pct": 100.0 * (t_hook / t_fluid - 1.0),
        "coupled_overhead_pct": 100.0 * (t_coupled / t_fluid - 1.0),
        "particle_step_s": t_coupled - t_hook,
        "body_substeps_per_step": max(1, math.ceil(dt / pm.bodies.step_dt() - 1e-9)),
    })
    return out


__all__ = ["run_bench", "bench_case"]
