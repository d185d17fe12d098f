"""Low-frequency sound speed of a uniform bubbly layer of two-way nuclei against the linear theory.

A weak sin^2 pressure pulse (``amplitude`` Pa over ``tau`` s, from the far-field face x_lo through a few cells
of pure water) crosses a layer of R0 = 10 um nuclei in equilibrium at 0.1 MPa, placed on a regular lattice
(SeedRegion.lattice) at void fraction ``void_fraction``.  The domain is a thin 3D channel: 3 cells across, with
symmetry planes on the four lateral sides (the lattice and its mirror images fill the cross-section uniformly),
extrapolation at x_hi.  The speed is the distance between two fluid probes in the layer (one pulse length apart)
over the time between the pulse peaks there (nuclei.report 'sound_speed'); reference: the omega -> 0 limit of
the linear theory with the model's own polytropic gas, gas pressure and surface tension (Wood's formula with
K = k p_g0 - 2 sigma / (3 R0)); ``wood_speed`` is Wood's with K = k p0.  Sizes follow the expected speed c:
the pulse is c tau long and ``cells_per_pulse`` cells; probes sit 0.5 and 1.5 pulse lengths into the layer.

Parameters: ``--param void_fraction=1e-4 .. 1e-2``, ``tau`` (30 us: f_rms = 0.58 / tau = 19 kHz = 0.057 f0,
the bubbles' resonance f0 = 340 kHz, so dispersion moves the group speed by ~0.5 %), ``cells_per_pulse`` (30).
"""
from __future__ import annotations

import math

from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, ProbeConfig, RegionState, TimeScheme)
from gpucav.nuclei.options import NucleiConfig, NucleiReport, SeedRegion, SizeConfig, SizeDistribution
from gpucav.nuclei.reports import bubble_stiffness, low_frequency_speed

DESCRIPTION = "weak pulse through a bubbly layer of two-way nuclei: low-frequency sound speed vs Wood + surface tension"
R0 = 10e-6  # [m]
P0 = 1.0e5  # ambient pressure [Pa]
C_WATER = 1483.0  # Tillotson water at 0.1 MPa, only to size the grid [m/s]
BUFFER = 8  # cells of pure water between the far-field face and the layer


def make_case(void_fraction: float = 1e-3, tau: float = 20e-6, cells_per_pulse: int = 20, amplitude: float = 2.0e3,
              width_cells: int = 2, **overrides) -> Case:
    a, tau = float(void_fraction), float(tau)
    if not 0.0 < a < 0.1:
        raise ValueError(f"void_fraction: must be in (0, 0.1), got {a}")
    lq = LiquidConfig()
    K = bubble_stiffness(1.4, P0 + 2 * lq.surface_tension / R0 - lq.vapor_pressure, lq.surface_tension, R0)
    c = low_frequency_speed(a, 1000.0, C_WATER, float(K))
    Lp = c * tau  # pulse length [m]
    dx = Lp / int(cells_per_pulse)
    Vb = 4.0 / 3.0 * math.pi * R0**3
    Ly = int(width_cells) * dx
    m = max(1, round(Ly / (Vb / a) ** (1.0 / 3.0)))  # lattice points across, lateral spacing Ly / m
    ax_spacing = Vb / (a * (Ly / m) ** 2)  # axial spacing that makes the void fraction exactly a
    x_layer = BUFFER * dx
    x_p0 = x_layer + 0.5 * Lp
    x_p1 = x_p0 + Lp
    nx = math.ceil((x_p1 + 1.25 * Lp) / dx)
    Lx = nx * dx
    n_axial = int((Lx - x_layer) / ax_spacing)
    centre = lambda x: (math.floor(x / dx) + 0.5) * dx  # noqa: E731  (probes on cell centres)
    region = SeedRegion(lo=(x_layer, 0.0, 0.0), hi=(x_layer + n_axial * ax_spacing, Ly, Ly), lattice=(n_axial, m, m),
                        size=SizeConfig(distribution=SizeDistribution.MONODISPERSE, R_median=R0, R_min=0.5 * R0,
                                        R_max=2 * R0))
    sym = Boundary.SYMMETRY
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),),
        axes=(AxisConfig(0.0, Lx, nx), AxisConfig(0.0, Ly, int(width_cells)), AxisConfig(0.0, Ly, int(width_cells))), time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=Boundary.FAR_FIELD, x_hi=Boundary.EXTRAPOLATION, y_lo=sym, y_hi=sym, z_lo=sym,
                                  z_hi=sym),
        initial=InitialConfig(background=RegionState(0, P0)),
        probes=ProbeConfig(points=((centre(x_p0), 0.5 * Ly, 0.5 * Ly), (centre(x_p1), 0.5 * Ly, 0.5 * Ly))))
    nuclei = NucleiConfig(regions=(region,), equilibrium_pressure=P0, gravity=(0.0, 0.0, 0.0), kernel_width=1.0,
                          max_stencil=int(width_cells), report=NucleiReport.SOUND_SPEED)
    t_end = BUFFER * dx / C_WATER + (x_p1 - x_layer) / c + 1.4 * tau
    case = Case(name="nuclei_sound_speed", description=DESCRIPTION,
                time=TimeConfig(t_end=t_end, cfl=0.3), output=OutputConfig(samples=600, checkpoints=0, plots=False),
                liquid=lq, driving=DrivingPressure(kind=DriveKind.SINE_SQUARED, p0=P0, amplitude=float(amplitude),
                                                   t0=0.0, t1=tau),
                fluid=fluid, nuclei=nuclei)
    return apply_overrides(case, overrides)
