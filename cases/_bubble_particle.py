"""Case recipe shared by the bubble-particle cases cases/fig21_*, fig23_*, fig26_* (paper sections 4.2-4.4).

The leading underscore keeps this helper out of `gpucav list`; the cases load it with gpucav.cases.sibling.

The bubble of Fig. 18 (R0 = 10 um air at 1 MPa in Tillotson water at 0.1 MPa) centred ``standoff`` above
the rigid wall z = 0, a cube of edge 13 um (density 2500 kg/m^3) on the wall at horizontal spacing ``d``
from the bubble's initial surface to the cube's near face, on the +x side (particle_dx > 0: pushed away).
3D half domain (symmetry plane y = 0), far-field sides, uniform cells of ``cell`` metres.  Default
cell 2.5 um (5 cells across the cube) is the coarse CPU version; the GPU version uses cell = 0.8 um (16
cells across the cube, the issue's minimum).

Far field: the radiation condition about the wall point under the bubble, (0, 0, 0)
(BoundaryConfig.far_field_origin; kernels/fluid/boundary.py).  The plane characteristic condition (origin
None, used here up to 962dced) reads the liquid's incompressible outflow u ~ R^2 R'/r^2 on sides 30-40 um
from the bubble as an outgoing wave, p - p_inf ~ rho c u (~1 MPa at R' ~ 5 m/s): the bubble crept to its
equilibrium radius (10 -> 16.9 um in 12 us on an H100 at 0.8 um, no maximum).  The wall point, not the
bubble centre: the bubble and its wall image are symmetric about it, so seen from there their flow is a
monopole with no dipole part (the residual of the condition's low-Mach limit u.e_R + phi/R = 0 over
the sides is 0.21 of the plane condition's u.n with the 40 um margins, 0.11 with 60 um, against 0.29 / 0.20
about the centre: /work/notes/bpfar.md).  ``margin`` (default MARGIN) is the distance from the bubble centre
to the x_lo and y_hi sides; the x_hi side is 0.75 margin beyond the cube, the top 0.875 margin above the
bubble centre (the proportions of the former 40 / 30 / 35 um box).
"""
from __future__ import annotations

import math

from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, Ellipsoid, FluidConfig, Geometry, InitialConfig,
                             MaterialConfig, ProbeConfig, RegionState)
from gpucav.materials import Eos
from gpucav.particles.options import BodyConfig, ParticlesConfig, Shape

R0 = 10e-6
P_GAS = 1.0e6
RHO_GAS = 11.89  # air at 1 MPa, 293 K
P_LIQUID = 1.0e5
EDGE = 13e-6
MARGIN = 60e-6  # bubble centre to the x_lo / y_hi far-field sides [m] (40e-6 up to 962dced)


def bubble_particle_case(name: str, description: str, *, d: float, standoff: float = 25e-6, cell: float = 2.5e-6,
                         t_end: float = 12e-6, margin: float = MARGIN) -> Case:
    xc = R0 + d + 0.5 * EDGE
    x_lo, x_hi = -margin, xc + 0.5 * EDGE + 0.75 * margin
    y_hi, z_hi = margin, standoff + 0.875 * margin
    n = lambda lo, hi: max(4, int(math.ceil((hi - lo) / cell)))  # noqa: E731
    water = MaterialConfig(name="water")
    air = MaterialConfig(name="air", eos=Eos.IDEAL_GAS, gamma=1.4)
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(water, air), thinc=True,
        axes=(AxisConfig(x_lo, x_hi, n(x_lo, x_hi)), AxisConfig(0.0, y_hi, n(0.0, y_hi)),
              AxisConfig(0.0, z_hi, n(0.0, z_hi))),
        boundaries=BoundaryConfig(x_lo=Boundary.FAR_FIELD, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.SYMMETRY,
                                  y_hi=Boundary.FAR_FIELD, z_lo=Boundary.WALL, z_hi=Boundary.FAR_FIELD,
                                  far_field_origin=(0.0, 0.0, 0.0)),
        initial=InitialConfig(background=RegionState(0, P_LIQUID),
                              bubbles=(Ellipsoid((0.0, 0.0, standoff), (R0, R0, R0), RegionState(1, P_GAS, RHO_GAS)),)),
        probes=ProbeConfig(wall_side="z_lo"))
    particles = ParticlesConfig(bodies=(BodyConfig(shape=Shape.CUBE, size=EDGE, density=2500.0,
                                                   position=(xc, 0.0, 0.5 * EDGE)),))
    return Case(name=name, description=description, time=TimeConfig(t_end=t_end, cfl=0.3),
                output=OutputConfig(samples=240, checkpoints=1, vtk_frames=0),
                liquid=LiquidConfig(density=1000.0, sound_speed=1483.0, viscosity=0.0, surface_tension=0.0),
                driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=P_LIQUID), fluid=fluid, particles=particles)


__all__ = ["bubble_particle_case", "R0", "EDGE", "MARGIN"]
