"""The Fig. 2 bubble as one two-way nucleus in still water, against the gpucav.bubble Keller-Herring ODE.

R0 = 10 um in equilibrium at 1 MPa, liquid at 0.1 MPa from t = 0 (R_max ~ 26 um, first minimum at ~5.6 us).
The nucleus sits at the corner of a 3D octant (three symmetry planes, share 1/8; far field with the spherical
radiation condition on the outer faces) on a uniform grid of ``cells``^3 cells of size dx = dx_over_Rmax * 25.7 um,
so the bubble stays below a cell for dx_over_Rmax >= 1; sigma = kernel_width * max(dx, R) (default 1.5).  Summary: R_max_error,
t_min_error, R_min_error relative to the ODE (nuclei.reference_ode).  Study points: --set
nuclei.kernel_width=0.5|1|1.5 and params dx_over_Rmax=1|2|4 (make_case(dx_over_Rmax=...));
tools/nuclei_single_bubble_study.py runs them all.  time.cfl = 0.3: the fluid's step is CFL dx / (|u| + c) per
axis, and the unsplit 3D update needs the sum over the three axes below 1 (at 0.4 an odd-even mode grew over
the whole grid at dx = 2 R_max and wrecked the bubble: R_max -17 %).
"""
from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, RegionState, TimeScheme)
from gpucav.nuclei.options import NucleiConfig, Nucleus

DESCRIPTION = "Fig. 2 bubble (10 um, 1 MPa -> 0.1 MPa) as one two-way nucleus in a 3D octant vs the Keller-Herring ODE"
R_MAX = 25.7e-6  # R_max of the Fig. 2 bubble (tests/golden/fig02_spherical_bubble.json) [m]


def make_case(dx_over_Rmax: float = 4.0, cells: int = 12, **overrides) -> Case:
    dx = float(dx_over_Rmax) * R_MAX
    ax = AxisConfig(0.0, int(cells) * dx, int(cells))
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),), axes=(ax, ax, ax),
        time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=Boundary.SYMMETRY, y_lo=Boundary.SYMMETRY, z_lo=Boundary.SYMMETRY,
                                  x_hi=Boundary.FAR_FIELD, y_hi=Boundary.FAR_FIELD, z_hi=Boundary.FAR_FIELD,
                                  far_field_origin=(0.0, 0.0, 0.0)),
        initial=InitialConfig(background=RegionState(0, 1.0e5)))
    nuclei = NucleiConfig(bubbles=(Nucleus(position=(0.0, 0.0, 0.0), R0=10e-6, equilibrium_pressure=1.0e6),),
                          move=False, gravity=(0.0, 0.0, 0.0), reference_ode=True, kernel_width=1.5)
    case = Case(name="nuclei_single_bubble", description=DESCRIPTION,
                time=TimeConfig(t_end=7e-6, cfl=0.3), output=OutputConfig(samples=100, checkpoints=0, plots=False),
                liquid=LiquidConfig(), driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=1.0e5),
                fluid=fluid, nuclei=nuclei)
    return apply_overrides(case, overrides)
