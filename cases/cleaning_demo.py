"""The flagship cleaning case (``make demo``): bubble, dirt particle and soft coating on one wall, one run.

PLANAR 2D (x-y, plane strain, per metre of depth); ``--param full3d=true`` is the same set-up in a 3D
quarter domain for a GPU (the CPU cannot run it in minutes).  Fluid, particle and coating are two-way
coupled in one run: the fluid's wall-pressure map loads the coating every fluid step and the coating's
surface velocity moves the fluid's wall; the particle feels the fluid's surface tractions and forces
the fluid back (Brinkman penalisation).

* Bubble: the paper's Fig. 18 bubble (R0 = 10 um of air at 1 MPa released in Tillotson water at
  0.1 MPa), here a gas cylinder centred ``standoff`` = 25 um above the wall on the symmetry plane x = 0,
  and a far-field pressure RISE (ramp 0.1 -> ``p_rise`` = 1 MPa over t_rise = 2.0 .. 2.5 us) that
  drives the collapse onto the wall.  Why: a released cylinder grows for > 7 us without collapsing (2D
  bubbles have a logarithmic far-field inertia), so the rise is what brings the collapse inside the CPU
  budget; the over-pressured start needs no tension in the liquid (a pressure DROP that grows a
  nucleus puts the Tillotson water, which has no phase change, below zero pressure for microseconds
  and needs a larger domain and longer run).
* Why not r-z: the r-z set-up (sphere on the axis under the bubble, coating disc) was tried first.  On
  3 um cells the r-z bubble grows prolate along the axis (at 1 us its axial half-extent is 25 um against
  a radial 16 um; fig18's finer 0.9 um axis cells show the same, 22 vs 19 um), reaches the particle and
  the far field at 2.5 us, and the time step falls to 1e-11 s there: not a demo.  Planar 2D also lets the
  particle slide, roll and lift, which r-z forbids on the axis.
* Dirt particle: a rigid square rod (edge ``particle_a`` = 10 um, 2500 kg/m^3) on the wall beside the
  bubble, its near face ``spacing`` = 5 um from the bubble's initial surface (as Fig. 21: d = 5 um);
  eq. 23 friction, penalty contact (k_n = 1e4 N/m per corner: 1e-8 m penetration under 1 MPa) with the
  rigid plane y = 0.  The x = 0 symmetry plane makes it one of a mirror pair.
* Soft coating: a ``coating_h`` = 20 um Johnson-Cook polyurea layer (yield 0.43 MPa) bonded to a rigid
  substrate, the strip |x| < ``coating_w`` under the bubble, absorbing edge; ``coating_w`` = 0 (default)
  ends the strip at the rod's near face, R0 + ``spacing`` = 15 um (until 2026-12-17 it was 20 um and ran
  5 um under the rod).  The particle sits beyond the coating's edge on the rigid wall (the coating module's layer starts at x = 0 and cannot
  leave a hole, so the particle is placed beside it, not in it); past the edge the fluid wall takes the
  edge's surface velocity (the coating module holds it constant outside the layer).  Load = wall
  pressure minus the initial 0.1 MPa; after the rise the 1 MPa ambient also presses on it (uniaxial
  strain: elastic).
* Fluid: viscous (water 1 mPa s, air 18 uPa s), no-slip wall y = 0 with the wall-pressure, impulse and
  wall-shear maps, far-field sides (radiation condition about the bubble centre), uniform ``cell`` = 2.8 um
  (8.2 cells per R_max = 22.8 um measured; the report states it), 100 um square.
* Report (gpucav/report.py; fluid.report = 'cleaning'): the terminal, report.md and cleaning_report.png:
  particle slide / lift / detachment and distances, pit depth and removed coating, peak wall pressure,
  impulse (reference 0.1 MPa: it includes the 0.9 MPa rise) and shear; VTK of fluid, wall, particle and
  coating as streams and together in all.pvd.

Limits: 2D planar bubble dynamics are not a sphere's (a cylinder grows slower and collapses softer);
the coarse grid (8.2 cells per R_max) smears the collapse load; the particle's contact plane is rigid.
"""
from __future__ import annotations

import math

from gpucav.cases import apply_overrides
from gpucav.coating.options import (Bottom, CoatingConfig, Coupling, Geometry as CoatingGeometry, LoadConfig,
                                    LoadSource, MaterialConfig as CoatingMaterial, MaterialModel, Preset, Side)
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, Ellipsoid, FluidConfig, Geometry,
                                  InitialConfig, MaterialConfig, ProbeConfig, RegionState, Report)
from gpucav.materials import Eos
from gpucav.particles.options import BodyConfig, ContactConfig, ParticlesConfig, Shape

DESCRIPTION = ("The cleaning demo (make demo): Fig. 18 bubble (10 um, 1 MPa) 25 um above a wall, collapse driven by a "
               "pressure rise, a 10 um rod beside a 20 um polyurea coating; fluid + particle + coating two-way in one "
               "planar 2D run (--param full3d=true: 3D quarter domain, GPU); cleaning report")

R0 = 10e-6
P_GAS = 1.0e6
RHO_GAS = 11.89  # air at 1 MPa, 293 K
P_LIQUID = 1.0e5


def make_case(full3d: bool = False, cell: float = 2.8e-6, standoff: float = 25e-6, particle_a: float = 10e-6,
              spacing: float = 5e-6, coating_h: float = 20e-6, coating_w: float = 0.0, domain: float = 100e-6,
              t_end: float = 5.8e-6, p_rise: float = 1.0e6, t_rise: float = 2.0e-6,
              **overrides) -> Case:
    n = int(math.ceil(domain / cell))
    water = MaterialConfig(name="water", viscosity=1.0e-3)
    air = MaterialConfig(name="air", eos=Eos.IDEAL_GAS, gamma=1.4, viscosity=1.8e-5)
    xp = R0 + spacing + 0.5 * particle_a  # particle centre, beside the bubble and beyond the coating's edge
    if full3d:
        geometry, side = Geometry.THREE_D, "z_lo"
        centre = (0.0, 0.0, standoff)
        axes = (AxisConfig(0.0, domain, n), AxisConfig(0.0, 0.5 * domain, int(math.ceil(n / 2))),
                AxisConfig(0.0, domain, n))
        bnd = BoundaryConfig(x_lo=Boundary.SYMMETRY, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.SYMMETRY,
                             y_hi=Boundary.FAR_FIELD, z_lo=Boundary.NO_SLIP_WALL, z_hi=Boundary.FAR_FIELD,
                             far_field_origin=centre)
        pos = (xp, 0.0, 0.5 * particle_a)
    else:
        geometry, side = Geometry.PLANAR_2D, "y_lo"
        centre = (0.0, standoff)
        axes = (AxisConfig(0.0, domain, n), AxisConfig(0.0, domain, n))
        bnd = BoundaryConfig(x_lo=Boundary.SYMMETRY, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.NO_SLIP_WALL,
                             y_hi=Boundary.FAR_FIELD, far_field_origin=centre)
        pos = (xp, 0.5 * particle_a, 0.0)
    fluid = FluidConfig(
        geometry=geometry, materials=(water, air), thinc=True, viscous=True, report=Report.CLEANING,
        axes=axes, boundaries=bnd,
        initial=InitialConfig(background=RegionState(0, P_LIQUID),
                              bubbles=(Ellipsoid(centre + (0.0,) * (3 - len(centre)), (R0, R0, R0),
                                                 RegionState(1, P_GAS, RHO_GAS)),)),
        probes=ProbeConfig(wall_side=side, wall_shear=True))
    particles = ParticlesConfig(bodies=(BodyConfig(shape=Shape.CUBE, size=particle_a, density=2500.0, position=pos),),
                                contact=ContactConfig(stiffness=1.0e4))
    coating = CoatingConfig(
        geometry=CoatingGeometry.THREE_D if full3d else CoatingGeometry.PLANAR, thickness=coating_h,
        width=coating_w if coating_w > 0 else R0 + spacing, cells_across=max(2, int(round(coating_h / (4.0 / 3.0 * cell)))), bottom=Bottom.BONDED,
        side=Side.ABSORBING, material=CoatingMaterial(model=MaterialModel.JOHNSON_COOK, preset=Preset.POLYUREA),
        load=LoadConfig(source=LoadSource.FLUID, coupling=Coupling.TWO_WAY, reference_pressure=P_LIQUID))
    case = Case(name="cleaning_demo", description=DESCRIPTION, time=TimeConfig(t_end=t_end, cfl=0.3 if full3d else 0.4),
                output=OutputConfig(samples=280, vtk_frames=8, checkpoints=0),
                liquid=LiquidConfig(density=1000.0, sound_speed=1483.0, viscosity=1.0e-3, surface_tension=0.0),
                driving=DrivingPressure(kind=DriveKind.RAMP, p0=P_LIQUID, p1=p_rise, t0=t_rise, t1=t_rise + 0.5e-6), fluid=fluid, particles=particles,
                coating=coating)
    return apply_overrides(case, overrides)
