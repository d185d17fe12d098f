#!/usr/bin/env python3
"""One violent two-way collapse under both coupled step limits (nuclei.step_limit 'grid' / 'bubble').

A 5 um nucleus at 1.5 MPa on the axis of an r-z grid (dx = 40 um, 16 x 32 cells), p_inf -1 MPa for 3 us (it grows
to ~91 um, 2.3 dx), then 6 MPa (violent collapse and rebounds), 6 us.  Prints one JSON line: R_max, t_min, R_min,
steps, the largest grid pressure, how many steps each nuclei limit held (below the fluid's own step) and the wall
time; saves R(t) and p_max(t) to violent_<args>.npz in the current directory.
Usage: python tools/nuclei_step_limit_compare.py STEP_LIMIT MAX_VOLUME_CHANGE COUPLING_CFL MAX_VOID_CHANGE
       (e.g. grid 0.05 0.4 0.02 / bubble 0.05 0.4 0.02; results for 46165a9 in the nuclei notes)
"""
import json
import sys
import time

import numpy as np

from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig, MaterialConfig, RegionState, TimeScheme)
from gpucav.nuclei.options import NucleiConfig, Nucleus, StepLimit
from gpucav.device import select
from gpucav.simulation import build_simulation


def main() -> None:
    mode, mvc, ccfl, mvd = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    dx, n = 40e-6, 16
    fluid = FluidConfig(geometry=Geometry.AXISYMMETRIC, materials=(MaterialConfig(name="water"),),
        axes=(AxisConfig(0.0, n * dx, n), AxisConfig(-n * dx, n * dx, 2 * n)), time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.FAR_FIELD, y_hi=Boundary.FAR_FIELD, far_field_origin=(0.0, 0.0)),
        initial=InitialConfig(background=RegionState(0, 1.5e6)))
    drv = DrivingPressure(kind=DriveKind.TABLE, p0=1.5e6, table_t=(0.0, 0.3e-6, 3.0e-6, 3.3e-6, 1e-4), table_p=(1.5e6, -1e6, -1e6, 6e6, 6e6))
    nuc = NucleiConfig(bubbles=(Nucleus(position=(0.0, 0.0, 0.0), R0=5e-6, equilibrium_pressure=1.5e6),), move=False, gravity=(0.0, 0.0, 0.0),
                       reference_ode=True, kernel_width=1.0, max_volume_change=mvc, coupling_cfl=ccfl, max_void_change=mvd,
                       step_limit=StepLimit(mode))
    c = Case(name="violent", time=TimeConfig(t_end=6e-6, cfl=0.4), output=OutputConfig(samples=300, checkpoints=0, plots=False),
             liquid=LiquidConfig(), driving=drv, fluid=fluid, nuclei=nuc).checked()
    t0 = time.time()
    sim = build_simulation(c, select("cpu"))
    lim = {"void": 0, "coupling": 0}
    orig = sim.nuclei.max_dt
    def md(t):
        d = orig(t); dv, dc = sim.nuclei.solver.limits
        fl = sim.fluid.max_dt(t)
        if d < fl: lim["void" if dv <= dc else "coupling"] += 1
        return d
    sim.nuclei.max_dt = md
    sim.advance(); s = sim.summary()
    ser = sim.series_arrays(); R = ser["nuclei_R0"]; t = ser["t"]
    out = {k: s[k][0] for k in ("nuclei_R_max", "nuclei_t_R_max", "nuclei_t_min", "nuclei_R_min", "R_max_error", "t_min_error", "R_min_error", "steps", "fluid_p_max", "nuclei_cap_hits", "nuclei_collapses") if k in s}
    out.update(mode=mode, mvc=mvc, ccfl=ccfl, mvd=mvd, limited=lim, wall=time.time() - t0, p_max_series=float(np.max(ser["fluid_p_max"])))
    print(json.dumps(out), flush=True)
    np.savez(f"violent_{mode}_{mvc}_{ccfl}_{mvd}.npz", t=t, R=R, pmax=ser["fluid_p_max"])


if __name__ == "__main__":
    main()
