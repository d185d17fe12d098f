"""Fig. 17 (paper 4.1): a cubic dirt particle held on the wall in a wall shear (boundary-layer) flow.

The paper shows a Navier-Stokes run of a cube in the boundary layer on a plate: the particle slows the flow
around it, leaves a wake 'shadow' with almost no flow behind it, a stagnation (high-pressure) region at its
upstream top corner and suction on its top and rear faces; without the particle the profile is the same at
every x and the pressure uniform.  Its flow parameters are not given; ours:

* the cube of Figs. 21-26 (edge a = 13 um, 2500 kg/m^3) held on the wall z = 0 (forces measured; --param
  free=true lets it slide and tumble with the default eq. 23 contact, no adhesion);
* a plane Couette flow u = G z over it, driven by a sliding top wall at H = 4 a (x-independent profile,
  uniform pressure, as the figure's caption requires of the undisturbed flow), periodic along x with period
  12 a, started from that profile; G from the particle Reynolds number Re = G a^2 / nu (default 10);
* water's density and viscosity (1000 kg/m^3, 1e-3 Pa s) with the sound speed lowered (stiffened gas,
  gamma 7.15) so that the top wall's Mach number is 0.05 (the flow is steady and nearly incompressible;
  compressibility effects ~ Ma^2 = 0.25 %), which keeps the acoustic step affordable;
* the body's forcing ramped in over 1 / G (coupling.ramp_time), t_end = 8 / G (see the series particle_Fx
  for how steady the loads are by then).

Default: the CPU-small run, 2D planar (the cube is a square rod; forces per its depth a), 6 cells across the
edge, ~3 min on one CPU core.  GPU: ``--param dim3=true --param cells_per_edge=16`` (3D half domain,
symmetry y = 0 and y = 4 a, i.e. a row of cubes 8 a apart across the flow).  Outputs (particles.report =
'shear', gpucav/particles/flowfield.py): fig17_shear_flow.png (velocity and streamlines, p - p_ref, u(z)
profiles), the stagnation / suction pressures and where they sit, the wake velocity ratio, drag, lift and
tumbling moment (surface-traction and Brinkman-reaction measures) in summary.json.
"""
from __future__ import annotations

import math

from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig, Layer,
                                  MaterialConfig, RegionState, SlidingWall)
from gpucav.materials import Eos
from gpucav.particles.options import BodyConfig, CouplingConfig, ParticlesConfig, Report, Shape
from gpucav.schema import ConfigError

DESCRIPTION = ("Fig. 17 (paper 4.1): 13 um cube held on the wall in a Couette shear flow (Re = G a^2/nu = 10, "
               "sliding top wall at 4 a); wake shadow, stagnation and suction; CPU-small 2D planar, 6 cells per "
               "edge; GPU: --param dim3=true --param cells_per_edge=16")

EDGE = 13e-6  # [m]
RHO = 1000.0  # [kg/m^3]
MU = 1.0e-3  # [Pa s]
P0 = 1.0e5  # [Pa]
GAMMA = 7.15


def make_case(re: float = 10.0, cells_per_edge: int = 6, dim3: bool = False, free: bool = False, mach: float = 0.05,
              **overrides) -> Case:
    if not (isinstance(re, (int, float)) and math.isfinite(re) and re > 0):
        raise ConfigError(f"re: must be a number > 0, got {re!r}")
    if not (isinstance(cells_per_edge, int) and cells_per_edge >= 2):
        raise ConfigError(f"cells_per_edge: must be an integer >= 2, got {cells_per_edge!r}")
    if not (isinstance(mach, (int, float)) and 0 < mach <= 0.3):
        raise ConfigError(f"mach: must be in (0, 0.3], got {mach!r}")
    a = EDGE
    G = re * (MU / RHO) / (a * a)  # shear rate [1/s]
    H, L = 4 * a, 12 * a
    U = G * H
    c = U / mach
    p_inf = RHO * c * c / GAMMA - P0  # stiffened gas: c^2 = gamma (p + p_inf) / rho
    liquid = MaterialConfig(name="liquid", eos=Eos.STIFFENED_GAS, gamma=GAMMA, p_inf=max(p_inf, 0.0), viscosity=MU)
    h = a / cells_per_edge
    nx, nz = int(round(L / h)), int(round(H / h))
    z_axis = 2 if dim3 else 1
    # the undisturbed Couette profile, one layer per cell row (u at the row's centre)
    layers = tuple(Layer(axis=z_axis, lo=k * h, hi=(k + 1) * h,
                         state=RegionState(0, P0, RHO, (G * (k + 0.5) * h, 0.0, 0.0)[:3 if dim3 else 2]))
                   for k in range(nz))
    pe, ns = Boundary.PERIODIC, Boundary.NO_SLIP_WALL
    if dim3:
        ny = int(round(4 * a / h))
        axes = (AxisConfig(-0.5 * L, 0.5 * L, nx), AxisConfig(0.0, 4 * a, ny), AxisConfig(0.0, H, nz))
        bounds = BoundaryConfig(x_lo=pe, x_hi=pe, y_lo=Boundary.SYMMETRY, y_hi=Boundary.SYMMETRY, z_lo=ns, z_hi=ns,
                                sliding_walls=(SlidingWall("z_hi", (U, 0.0, 0.0)),))
        geometry, position = Geometry.THREE_D, (0.0, 0.0, 0.5 * a)
    else:
        axes = (AxisConfig(-0.5 * L, 0.5 * L, nx), AxisConfig(0.0, H, nz))
        bounds = BoundaryConfig(x_lo=pe, x_hi=pe, y_lo=ns, y_hi=ns, sliding_walls=(SlidingWall("y_hi", (U, 0.0)),))
        geometry, position = Geometry.PLANAR_2D, (0.0, 0.5 * a, 0.0)
    fluid = FluidConfig(geometry=geometry, materials=(liquid,), viscous=True, axes=axes, boundaries=bounds,
                        initial=InitialConfig(background=RegionState(0, P0, RHO), layers=layers))
    body = BodyConfig(shape=Shape.CUBE, size=a, density=2500.0, position=position, fixed=not free)
    # the body's forcing ramps in over 1 / G (~7 acoustic crossings of the box): stopping the liquid inside it at
    # once sends a pressure burst ~ rho c G a that rings on between the walls far longer than the run
    particles = ParticlesConfig(bodies=(body,), report=Report.SHEAR, coupling=CouplingConfig(ramp_time=1.0 / G))
    case = Case(name="fig17_particle_in_shear", description=DESCRIPTION,
                time=TimeConfig(t_end=8.0 / G, cfl=0.3 if dim3 else 0.4), output=OutputConfig(samples=160, checkpoints=1, vtk_frames=4),
                liquid=LiquidConfig(density=RHO, sound_speed=c, viscosity=MU, surface_tension=0.0),
                driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=P0), fluid=fluid, particles=particles)
    return apply_overrides(case, overrides)
