"""One nucleus that grows past the cell size, becomes resolved gas, collapses and goes back to a nucleus (issue 12).

A 3.2 um air nucleus (0.91 dx) in equilibrium at p0 = 10 MPa sits at the corner of a 3D octant (three symmetry
planes through its centre, far field with the spherical radiation condition on the outer faces; water + air in
the fluid, 12^3 cells of dx = 3.5 um).  The far field dips as p0 - dip sin^2(pi t / tau) (dip 9.7 MPa: down to
0.3 MPa, tau = 1 us) and comes back: in the Keller-Herring ODE the bubble grows to R_max = 2.38 R0 = 2.2 dx at
0.64 us and collapses hard at ~0.78 us.  It converts to resolved gas when it passes up_radius = 1 dx while
growing (~0.15 us), and back to a nucleus when the pocket's equivalent radius falls below down_radius = 1.5 dx
while shrinking (~0.80 us); the run stops at 0.82 us.  Surface tension, vapour and viscosity are off in the
nucleus so that the nucleus, the resolved pocket (which has none of them) and the ODE describe the same bubble.
The liquid stays in compression throughout (the lowest far-field pressure is 0.3 MPa): tension is where both
the two-way nucleus at R ~ dx and the six-equation relaxation (trace gas in every liquid cell expands) fail
today, see the README; a larger growth than ~2.4x needs tension, so the resolved phase spans 1 .. 2.3 dx only.

Summary (nuclei.conversion with reference_ode): conversions_up / conversions_down, R_eq_error_max (equivalent
radius of nucleus id 0 -- its R as a nucleus, the pocket's R_eq when resolved -- against gpucav.bubble's
Keller-Herring ODE at p_enc = p_inf(t), every step), R_eq_error_resolved_max / R_eq_error_after_down_max (each
phase against the ODE restarted from the conversion's state), gas_mass_error (largest relative change of the
total gas mass at a conversion), pressure_spike (largest deviation of the probe pressure from a cubic fit over
+-2 r/c around a conversion, as a fraction of the driving amplitude; pressure_spike_floor: the same measure far
from any conversion).

Params: dx, cells, R0, p0, dip, tau, t_end, up / down (radii in cells), kernel_width.  A finer grid (GPU:
``--param dx=0.875e-6 --param cells=48 --param up=3 --param down=3``) puts the nucleus above up_radius from the
start: it converts as soon as it grows and the resolved phase has 3.7 .. 8.7 cells per radius.  down_radius above
up_radius is allowed (a pocket must first grow past it, ``armed``): the way back then happens while the pocket is
still resolved; with down = up = 1 dx it happens in the last, unresolved instants of the collapse (R' -445 m/s
measured) and the two-way nucleus that takes over rebounds wildly (blocker 1 of the README).

The fluid relaxes with ``relaxation_energy = 'relaxed_mass'`` (kernels/fluid/relax.py: the phase work at the
relaxed pressure, not at the pre-relaxation mixture pressure, and the cell's energy discrepancy given to the
phases by mass fraction, not by the reset at fixed alpha): with the default 'frozen' the pocket's gas, which
lives in mixed cells at 1-4 cells per radius, is heated every step (mean gas pressure +57 % over its adiabat at
R_max on 12^3, +16 % on 24^3, proportional to dt); 'relaxed_mass' leaves +1.7 % / +1.1 % (+6.7 % / +5.9 %
before the way back), independent of dt.  Measured (docs/notes/relax-entropy.md, tools/conversion_diagnosis.py):
R_eq_error_max 147 -> 63 % (12^3) and 97 -> 64 % (24^3), the resolved phase against its restarted ODE
15.6 -> 12.9 % (now the growth deficit of a 1-2-cell sphere) and 8.4 -> 2.4 %; the nucleus after the way back
4.2 -> 11.9 % and 16.7 -> 25.9 % (an earlier way back, cooler gas).

The nucleus after the way back (docs/notes/issue12-after-down.md): its self-correction takes the kernel width's
rate into account (``nuclei.self_correction_width_rate``: sigma = kernel_width R shrinks with the collapsing
nucleus above dx, which the former correction missed, 0.8 MPa at 0.76 us on 12^3, ~2 MPa on 24^3), its Gaussian is
not truncated (``max_stencil`` 3 sigma up to R = max(up, down) dx: a cut kernel made its own field 1.34 x the
correction's on 24^3), and the way back gives the pocket's cells the nucleus' smoothed flow
(``conversion.down_velocity`` 'region', the default now: the old rule left the centre of a smeared pocket moving
outward, p -> 0 there for 13 ns).  Measured: the nucleus after the way back 11.9 -> 9.9 % (12^3) and 25.9 -> 9.9 %
(24^3) off its restarted ODE, R_eq_error_max 63 -> 55 % and 64.5 -> 47 %; what is left sits at the collapse
minimum (a 1.4 ns shift) and in a near field ~0.8 MPa deeper than the model's in the fast collapse (not located).
"""
import math

from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, ProbeConfig, RegionState, TimeScheme)
from gpucav.materials import Eos
from gpucav.nuclei.options import ConversionConfig, NucleiConfig, Nucleus

DESCRIPTION = ("3.2 um nucleus (0.9 dx) in a sin^2 dip 10 -> 0.3 MPa: grows past 1 dx -> resolved gas -> collapses "
               "below 1.5 dx -> nucleus; R_eq vs the Keller-Herring ODE, gas mass, pressure spike")


def make_case(dx: float = 3.5e-6, cells: int = 12, R0: float = 3.2e-6, p0: float = 1.0e7, dip: float = 9.7e6,
              tau: float = 1.0e-6, t_end: float = 0.82e-6, up: float = 1.0, down: float = 1.5,
              kernel_width: float = 1.5, **overrides) -> Case:
    n = int(cells)
    ax = AxisConfig(0.0, n * float(dx), n)
    water = MaterialConfig(name="water")
    air = MaterialConfig(name="air", eos=Eos.IDEAL_GAS, gamma=1.4)
    probe = (min(n - 2.5, 0.75 * n) * float(dx), 0.5 * float(dx), 0.5 * float(dx))  # 3/4 out along x, first row
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(water, air), axes=(ax, ax, ax), thinc=True,
        time_scheme=TimeScheme.SSP_RK2, relaxation_energy="relaxed_mass",
        boundaries=BoundaryConfig(x_lo=Boundary.SYMMETRY, y_lo=Boundary.SYMMETRY, z_lo=Boundary.SYMMETRY,
                                  x_hi=Boundary.FAR_FIELD, y_hi=Boundary.FAR_FIELD, z_hi=Boundary.FAR_FIELD,
                                  far_field_origin=(0.0, 0.0, 0.0)),
        initial=InitialConfig(background=RegionState(0, float(p0))), probes=ProbeConfig(points=(probe,)))
    # the nucleus' Gaussian (sigma = kernel_width max(dx, R)) whole to 3 sigma up to R = max(up, down) dx, the
    # largest it has as a nucleus: a truncated kernel makes its own sampled field larger than the self-correction's
    # 1 / (sigma sqrt(pi)) (1.34 x at sigma = 4.5 dx cut at 6 cells, the default cap)
    stencil = max(6, math.ceil(3.0 * float(kernel_width) * max(float(up), float(down), 1.0)) + 1)
    nuclei = NucleiConfig(
        bubbles=(Nucleus(position=(0.0, 0.0, 0.0), R0=float(R0), equilibrium_pressure=float(p0)),),
        move=False, gravity=(0.0, 0.0, 0.0), reference_ode=True, kernel_width=float(kernel_width),
        max_stencil=stencil, self_correction_width_rate=True,
        include_vapor=False, include_surface_tension=False, include_viscosity=False,
        conversion=ConversionConfig(up_radius=float(up), down_radius=float(down)))
    case = Case(name="nuclei_conversion", description=DESCRIPTION,
                time=TimeConfig(t_end=float(t_end), cfl=0.3),
                output=OutputConfig(samples=60, checkpoints=0, plots=False),
                liquid=LiquidConfig(density=1000.0, sound_speed=1483.0, viscosity=0.0, surface_tension=0.0),
                driving=DrivingPressure(kind=DriveKind.SINE_SQUARED, p0=float(p0), amplitude=-float(dip), t0=0.0,
                                        t1=float(tau)),
                fluid=fluid, nuclei=nuclei)
    return apply_overrides(case, overrides)
