"""MPM coating benchmark: particle-steps per second (``gpucav bench coating``).

Geometry: a thin layer on a rigid substrate (3D quarter domain by default, or
``geometry=axisymmetric``), the grid fitted to it, Johnson-Cook polyurea with the
rate term, adiabatic heating, failure, top traction, F-bar and absorbing sides
all on.  The layer is loaded until at least ``min_yield`` of the particles have
yielded, then ``steps`` sub-steps are timed (device synchronised).

    gpucav bench coating --device cpu --arg particles=20000 --arg steps=20
    gpucav bench coating --device cuda --arg particles=1000000 --arg precision=float32

``--arg legacy=tools/bench_legacy`` also times the frozen pre-unification solver
(benchmark-only copy, loaded from that folder at run time; gpucav never imports
it) on the same configuration in the same call, after the new one, and reports
``speedup_new_over_legacy`` (> 1: the unified code is faster).
"""
from __future__ import annotations

import gc
import importlib
import math
import sys
import time
from pathlib import Path

import numpy as np

from .options import (Bottom, CoatingConfig, Geometry, LoadConfig, MaterialConfig, MaterialModel, Preset, Side,
                      Spatial, Temporal)
from .solver import CoatingMPM


def _legacy_solver(folder: str, geo: Geometry):
    """The frozen pre-unification solver class from ``folder`` (a package directory)."""
    path = Path(folder).resolve()
    if not (path / "__init__.py").is_file():
        raise ValueError(f"legacy: {folder!r} is not a package folder (expected tools/bench_legacy)")
    if str(path.parent) not in sys.path:
        sys.path.insert(0, str(path.parent))
    if geo == Geometry.THREE_D:
        return importlib.import_module(f"{path.name}.solver3d").CoatingMPM3D
    return importlib.import_module(f"{path.name}.solver").CoatingMPM


def _time(Solver, cfg, device, precision: str, steps: int, min_yield: float, max_warmup: int) -> dict:
    """Build, compile, load until min_yield of the particles yield, then time ``steps`` sub-steps."""
    t0 = time.perf_counter()
    mpm = Solver(cfg, device, precision=precision)
    dt = mpm.stable_dt() * 0.8  # |v| grows under load; keep margin without host reads
    t, warm = 0.0, 0
    mpm.substep(dt, mpm.synthetic_scale(t))  # compiles every kernel
    mpm.ti.sync()
    t_compile = time.perf_counter() - t0
    yielded = 0.0
    while warm < max_warmup:
        for _ in range(20):
            mpm.substep(dt, mpm.synthetic_scale(t))
            t += dt
            warm += 1
        yielded = float(np.mean(mpm.ep.to_numpy() > 0))
        if yielded >= min_yield:
            break
    mpm.ti.sync()
    t1 = time.perf_counter()
    for _ in range(steps):
        mpm.substep(dt, mpm.synthetic_scale(t))
        t += dt
    mpm.ti.sync()
    elapsed = time.perf_counter() - t1
    yielded = float(np.mean(mpm.ep.to_numpy() > 0))
    rate = mpm.n * steps / elapsed
    out = {"particles": mpm.n, "grid": "x".join(str(v) for v in (mpm.nx, mpm.ny, getattr(mpm, "nz", None)) if v),
           "steps": steps, "warmup_steps": warm, "yielding_fraction": yielded, "seconds": elapsed,
           "compile_seconds": t_compile, "particle_steps_per_s": rate, "ns_per_particle_step": 1e9 / rate}
    del mpm
    gc.collect()  # free the device arrays before a second solver is built
    return out


def run_bench(device, *, particles: int = 1_000_000, steps: int = 200, precision: str = "float32",
              cells_across: int = 16, min_yield: float = 0.1, max_warmup: int = 4000, geometry: str = "3d",
              legacy: str | None = None, **_ignored) -> dict:
    particles, steps, cells_across = int(particles), int(steps), int(cells_across)
    geo = Geometry(geometry)
    thickness = 100e-6
    ppc = 2
    hp = thickness / (cells_across * ppc)
    per_column = cells_across * ppc
    if geo == Geometry.THREE_D:
        ncol = max(8, int(math.ceil(math.sqrt(particles / per_column))))
    else:
        ncol = max(8, int(math.ceil(particles / per_column)))
    width = ncol * hp
    cfg = CoatingConfig(
        geometry=geo, thickness=thickness, width=width, cells_across=cells_across,
        particles_per_cell=ppc, headroom=0.25, bottom=Bottom.BONDED, side=Side.ABSORBING, fbar=True,
        material=MaterialConfig(model=MaterialModel.JOHNSON_COOK, preset=Preset.POLYUREA,
                                failure_plastic_strain=5.0),
        # wide load so the yielding zone grows with the layer: a quarter of the width
        load=LoadConfig(amplitude=100e6, radius=0.25 * width, spatial=Spatial.GAUSSIAN, temporal=Temporal.STEP,
                        t_peak=20e-9),
    )
    old_cls = _legacy_solver(legacy, geo) if legacy else None
    new = _time(CoatingMPM, cfg, device, precision, steps, min_yield, max_warmup)
    result = {
        "benchmark": f"coating MPM ({geo.value}, Johnson-Cook, F-bar, APIC, quadratic B-splines)",
        "device": f"{device.kind.value} ({device.name})", "precision": precision, **new,
    }
    print(f"coating MPM: {new['particles']} particles, {steps} steps on {result['device']} [{precision}]: "
          f"{new['particle_steps_per_s']:.3e} particle-steps/s ({new['yielding_fraction']:.0%} yielding)")
    if old_cls is not None:
        old = _time(old_cls, cfg, device, precision, steps, min_yield, max_warmup)
        result["legacy"] = {"code": f"{legacy} (frozen pre-unification solver)", **old}
        result["speedup_new_over_legacy"] = new["particle_steps_per_s"] / old["particle_steps_per_s"]
        print(f"legacy MPM:  {old['particles']} particles: {old['particle_steps_per_s']:.3e} particle-steps/s "
              f"({old['yielding_fraction']:.0%} yielding); new/legacy = {result['speedup_new_over_legacy']:.3f}")
    return result
