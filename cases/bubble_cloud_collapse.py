"""A spherical cloud of two-way nuclei collapsing under a sin^2 pressure dip (issue 11's cloud case).

``bubbles`` nuclei of R0 (2 um) at least ``spacing`` (20 um) apart in a ball of ``cloud_radius`` (232 um), in
equilibrium at p0 = 0.1 MPa; the far field follows p = p0 - dp sin^2(pi t / tau) for t < tau, p0 after (dp =
0.13 MPa: p_min = -30 kPa, below the Blake threshold; tau = 1.75 us).  The run is the octant x, y, z >= 0 of
the cloud (three symmetry planes through its centre, spherical radiation condition on the outer faces at
``extent`` cloud radii): bubbles / 8 nuclei, each at least spacing / 2 from the planes so that the mirror images
keep the spacing too.  Summary (nuclei.report 'cloud'): per radial shell the mean time of the first collapse and
the peak gas pressure there, against the isolated bubble (the Keller-Miksis ODE at p_enc = p_inf(t)); the
collapse runs from the outside in, inner shells later and harder.

CPU-small: the defaults (dx = 40 um, 15^3 cells).  GPU: ``--param dx=5e-6`` (116^3 cells, dx / R_max ~ 1) or
``--param dx=10e-6``; ``--param bubbles=2000 --param cloud_radius=464e-6`` for a bigger cloud.
"""
from __future__ import annotations

import math

import numpy as np

from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, RegionState, TimeScheme)
from gpucav.nuclei.options import NucleiConfig, NucleiReport, Nucleus

DESCRIPTION = "spherical cloud of 2 um two-way nuclei under a 1.75 us sin^2 dip to -30 kPa: per-shell collapse vs the ODE"
P0 = 1.0e5  # [Pa]


def octant_positions(bubbles: int, cloud_radius: float, spacing: float, seed: int = 11) -> np.ndarray:
    """round(bubbles / 8) points in the octant part of the ball, pairwise >= spacing apart and >= spacing / 2 from
    the three planes (so the images keep the spacing), by random sequential addition (numpy PCG64, ``seed``)."""
    rng = np.random.default_rng(seed)
    want = max(1, round(bubbles / 8))
    pts: list[np.ndarray] = []
    tries = 0
    while len(pts) < want:
        tries += 1
        if tries > 2000 * want:
            raise ValueError(f"bubbles: cannot place {want} nuclei {spacing} m apart in the octant of radius {cloud_radius} m")
        x = rng.uniform(0.5 * spacing, cloud_radius, 3)
        if np.linalg.norm(x) > cloud_radius:
            continue
        if pts and np.min(np.linalg.norm(np.asarray(pts) - x, axis=1)) < spacing:
            continue
        pts.append(x)
    return np.asarray(pts)


def make_case(bubbles: int = 250, R0: float = 2e-6, cloud_radius: float = 232e-6, spacing: float = 20e-6,
              dx: float = 40e-6, extent: float = 2.5, dp: float = 0.13e6, tau: float = 1.75e-6, t_end: float = 6e-6,
              seed: int = 11, **overrides) -> Case:
    pos = octant_positions(int(bubbles), float(cloud_radius), float(spacing), int(seed))
    n = max(4, math.ceil(float(extent) * float(cloud_radius) / float(dx)))
    ax = AxisConfig(0.0, n * float(dx), n)
    ff, sym = Boundary.FAR_FIELD, Boundary.SYMMETRY
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),), axes=(ax, ax, ax),
        time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=sym, y_lo=sym, z_lo=sym, x_hi=ff, y_hi=ff, z_hi=ff, far_field_origin=(0.0, 0.0, 0.0)),
        initial=InitialConfig(background=RegionState(0, P0)))
    nuclei = NucleiConfig(bubbles=tuple(Nucleus(position=tuple(float(v) for v in x), R0=float(R0)) for x in pos),
                          equilibrium_pressure=P0, gravity=(0.0, 0.0, 0.0), kernel_width=1.5,
                          report=NucleiReport.CLOUD, cloud_center=(0.0, 0.0, 0.0), cloud_radius=float(cloud_radius),
                          shells=4)
    case = Case(name="bubble_cloud_collapse", description=DESCRIPTION,
                time=TimeConfig(t_end=float(t_end), cfl=0.3), output=OutputConfig(samples=200, checkpoints=0, plots=False),
                liquid=LiquidConfig(),
                driving=DrivingPressure(kind=DriveKind.SINE_SQUARED, p0=P0, amplitude=-float(dp), t0=0.0, t1=float(tau)),
                fluid=fluid, nuclei=nuclei)
    return apply_overrides(case, overrides)
