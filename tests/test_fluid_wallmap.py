"""The 3D wall-pressure map handed to the coating is ordered like WallLoad.coords."""
import numpy as np

from test_fluid_helpers import AIR, WATER_TILLOTSON
from gpucav.config import Case, OutputConfig, TimeConfig
from gpucav.device import select
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, Ellipsoid, FluidConfig, Geometry,
                                  InitialConfig, RegionState)
from gpucav.simulation import build_simulation


def test_3d_wall_map_axes_follow_coords():
    """Non-square z_lo wall (6 x-cells, 4 y-cells) with a 5 MPa gas body over the x > 0 half: after a few
    steps the map has shape (len(x), len(y)) and its high-pressure rows are those with x > 0.  A map left
    in the device's (y, x) order would have shape (4, 6) and fail here."""
    L = 1e-3
    sides = {s: Boundary.EXTRAPOLATION for s in ("x_lo", "x_hi", "y_lo", "y_hi", "z_hi")}
    cfg = FluidConfig(geometry=Geometry.THREE_D,
                      axes=(AxisConfig(-L, L, 6), AxisConfig(-L, L, 4), AxisConfig(0, L, 3)),
                      materials=(WATER_TILLOTSON, AIR), boundaries=BoundaryConfig(z_lo=Boundary.WALL, **sides),
                      initial=InitialConfig(background=RegionState(0, 1e5, None, (0, 0, 0)),
                                            bubbles=(Ellipsoid((0.7 * L, 0, 0), (0.5 * L, 3 * L, 0.6 * L),
                                                               RegionState(1, 5e6, 60.0, (0, 0, 0))),)))
    case = Case(fluid=cfg, time=TimeConfig(t_end=2e-8, cfl=0.3), output=OutputConfig(samples=2, checkpoints=0, plots=False))
    sim = build_simulation(case.checked(), select("cpu"))
    sim.advance()
    load = sim.fluid.wall_pressure()
    x, y = load.coords
    assert load.pressure.shape == (x.size, y.size) == (6, 4)
    hot = load.pressure[x > 0].mean()
    cold = load.pressure[x < -0.5 * L].mean()
    assert hot > 10 * cold, (hot, cold)
