"""Gas-bubble collapse in free field, compressible axisymmetric solver vs Keller-Herring (gpucav.bubble)."""
from gpucav.cases import apply_overrides
from gpucav.config import (BubbleModel, Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig,
                           SphericalBubbleConfig, TimeConfig)
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, Ellipsoid, FluidConfig, Geometry,
                                  InitialConfig, MaterialConfig, RegionState, TimeScheme)
from gpucav.materials import Eos

DESCRIPTION = ("R0 = 50 um air bubble (10 kPa) collapsing in Tillotson water at 1 MPa, r-z half space; "
               "fluid_R_eq(t) vs Keller-Herring R(t)")

R0 = 50e-6
P_LIQUID = 1.0e6
P_GAS = 1.0e4
RHO_GAS = 0.1189  # air at 10 kPa, 293 K
RHO_L, C_L = 1000.0, 1483.0  # Keller-Herring liquid (Tillotson water at 1 MPa: 1000.4 kg/m^3, 1486 m/s)
# Keller-Herring starts with the wall velocity of the acoustic initial layer, -(p_inf - p_g0) / (rho c):
# the fluid starts with the 1 MPa liquid at rest against the 10 kPa gas, and that pressure step sets the
# wall moving at once (linear acoustics: R' = (p_B - p_inf) / (rho c) + int (p_B - p_inf) dt / (rho R)),
# which the ODE started from rest misses (-0.67 m/s; R(1 us) 2.5 % lower; tools/rayleigh_lag_study.py)
RDOT0 = -(P_LIQUID - P_GAS) / (RHO_L * C_L)


def build(name: str, description: str, geometry: Geometry, axes, boundaries: BoundaryConfig, overrides) -> Case:
    """The collapse case on the given grid (shared with rayleigh_collapse_compressible_3d)."""
    water = MaterialConfig(name="water")
    air = MaterialConfig(name="air", eos=Eos.IDEAL_GAS, gamma=1.4)
    fluid = FluidConfig(
        geometry=geometry, materials=(water, air), thinc=True, time_scheme=TimeScheme.SSP_RK2, axes=axes,
        boundaries=boundaries,
        initial=InitialConfig(background=RegionState(0, P_LIQUID),
                              bubbles=(Ellipsoid((0.0, 0.0, 0.0), (R0, R0, R0), RegionState(1, P_GAS, RHO_GAS)),)))
    bubble = SphericalBubbleConfig(model=BubbleModel.KELLER_HERRING, R0=R0, Rdot0=RDOT0, equilibrium_pressure=None,
                                   p_gas0=P_GAS, polytropic_k=1.4, include_vapor=False,
                                   include_surface_tension=False, include_viscosity=False)
    case = Case(name=name, description=description,
                time=TimeConfig(t_end=1.8e-6, cfl=0.3 if geometry is Geometry.THREE_D else 0.4), output=OutputConfig(samples=200, checkpoints=1),
                liquid=LiquidConfig(density=RHO_L, sound_speed=C_L, viscosity=0.0, surface_tension=0.0),
                driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=P_LIQUID), bubble=bubble, fluid=fluid)
    return apply_overrides(case, overrides)


def make_case(**overrides) -> Case:
    L = 40 * R0
    axis = AxisConfig(0.0, L, 96, stretch=4.0, cluster_at=0.0)
    return build("rayleigh_collapse_compressible", DESCRIPTION, Geometry.AXISYMMETRIC, (axis, axis),
                 BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.SYMMETRY,
                                y_hi=Boundary.FAR_FIELD, far_field_origin=(0.0, 0.0)), overrides)
