"""Test case of tests/test_mpi_nuclei.py: two-way nuclei carried by a uniform stream across the block faces.

A 16 x 12 x 8 box of 20 um cells (320 x 240 x 160 um) of water streaming at u = (150, -100, 0) m/s:
extrapolation (open) sides in x and y, symmetry planes at z_lo and z_hi.  26 nuclei of R0 = 3..6 um in
equilibrium at 0.2 MPa (they grow in the 0.1 MPa stream, two-way: their volume rate and drag reaction
drive the fluid), moving with the stream: rows placed just upstream of x = 160 um (the block face of a
2- and of a 2 x 2-rank split) and of y = 120 um (the second face of the 2 x 2 split), which they cross
over the 60 ns run (the stream moves them 9 um in x and 6 um in y, the cells are 20 um), three near x_hi that
leave the grid (removed), one on the z_lo symmetry plane (share 1/2), others near z_lo (stencils folded
at the plane) and near the corners of the blocks; nuclei injected through x_lo at 8.5e7 1/s (5 over the run).
kernel_width 1.5: sigma = 1.5 dx, stencils of +-5 cells, wider than the 2-cell fluid halo and about
as wide as the blocks (6 cells in y on 2 x 2 ranks).
"""
import numpy as np

from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, RegionState, TimeScheme)
from gpucav.nuclei.options import InflowInjection, NucleiConfig, Nucleus, SizeConfig, SizeDistribution

DX = 20e-6
U = (150.0, -100.0, 0.0)


def _positions() -> np.ndarray:
    rng = np.random.default_rng(19)
    rows = [
        np.column_stack([np.full(6, 153e-6), np.linspace(30e-6, 210e-6, 6), rng.uniform(5e-6, 150e-6, 6)]),
        np.column_stack([np.linspace(30e-6, 290e-6, 6), np.full(6, 124.5e-6), rng.uniform(5e-6, 150e-6, 6)]),
        np.array([[155e-6, 124e-6, 40e-6], [158e-6, 121e-6, 3e-6], [313e-6, 60e-6, 80e-6], [315e-6, 180e-6, 20e-6],
                  [317e-6, 100e-6, 120e-6], [100e-6, 60e-6, 0.0], [40e-6, 225e-6, 155e-6], [250e-6, 15e-6, 8e-6]]),
        rng.uniform((10e-6, 10e-6, 10e-6), (300e-6, 230e-6, 150e-6), (6, 3)),
    ]
    return np.concatenate(rows)


def make_case(**overrides) -> Case:
    ax = [AxisConfig(0.0, n * DX, n) for n in (16, 12, 8)]
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),), axes=tuple(ax),
        time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=Boundary.EXTRAPOLATION, x_hi=Boundary.EXTRAPOLATION,
                                  y_lo=Boundary.EXTRAPOLATION, y_hi=Boundary.EXTRAPOLATION,
                                  z_lo=Boundary.SYMMETRY, z_hi=Boundary.SYMMETRY),
        initial=InitialConfig(background=RegionState(0, 1.0e5, velocity=U)))
    pos = _positions()
    R0 = np.linspace(3e-6, 6e-6, len(pos))
    bubbles = tuple(Nucleus(position=tuple(float(v) for v in x), R0=float(r), velocity=U, equilibrium_pressure=2.0e5)
                    for x, r in zip(pos, R0))
    inflow = InflowInjection(side="x_lo", lo=(0.0, 20e-6, 20e-6), hi=(0.0, 220e-6, 140e-6), rate=8.5e7, velocity=U,
                             size=SizeConfig(distribution=SizeDistribution.LOG_NORMAL, R_median=3e-6, ln_sigma=0.3,
                                             R_min=1e-6, R_max=6e-6))
    nuclei = NucleiConfig(bubbles=bubbles, inflow=inflow, gravity=(0.0, 0.0, 0.0), kernel_width=1.5)
    case = Case(name="mpi_nuclei_stream", description="two-way nuclei carried across MPI block faces (test)",
                time=TimeConfig(t_end=6.0e-8, cfl=0.3), output=OutputConfig(samples=5, checkpoints=0, plots=False),
                liquid=LiquidConfig(), driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=1.0e5),
                fluid=fluid, nuclei=nuclei)
    return apply_overrides(case, overrides)
