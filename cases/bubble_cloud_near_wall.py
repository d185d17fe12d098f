"""A spherical cloud of two-way nuclei near a rigid wall, driven by a pressure drop and a rise (issue 11).

``bubbles`` nuclei of R0 (2 um) at least ``spacing`` (20 um) apart in a ball of ``cloud_radius`` (232 um) whose
centre sits ``standoff`` cloud radii above the wall z = 0; the far field follows a sin^2 dip from p0 = 0.1 MPa by
``dp`` (0.13 MPa: -30 kPa, below the Blake threshold) over ``tau`` (1.75 us), then a sin^2 rise to ``p_rise``
(0.5 MPa) over ``t_rise`` (1.75 us) that it keeps.  The run is the quarter x, y >= 0 (two symmetry planes through
the cloud's centre, the wall at z_lo, spherical radiation condition about the wall point under the cloud on the
outer faces); nuclei at least spacing / 2 from the planes and R0 from the wall.

Summary: the wall's pressure history under the cloud (series fluid_p_wall_center, plot fluid_pressures.png),
peak_wall_pressure / peak_wall_center_pressure / t_peak_wall_center, peak_wall_impulse (int (p - p0) dt) and
where the peak pressure and impulse sit (r_peak_wall_pressure, r_peak_wall_impulse: distance from the point
under the cloud), the wall maps as VTK (fluid_wall: peak, impulse, p; ``output.vtk_frames``), and the cloud
report of nuclei.report 'cloud' (per shell about the cloud centre against the isolated bubble and against the
interacting-bubble model with the wall as a mirror, gpucav/nuclei/cloud_reference.py).

CPU-small: the defaults (dx = 40 um, 15 x 15 x 24 cells, 62 nuclei).  GPU:
``gpucav run bubble_cloud_near_wall --device cuda --param dx=5e-6 --set output.vtk_frames=60`` (116 x 116 x 186
cells, dx / R_max ~ 1); ``--param bubbles=2000 --param cloud_radius=464e-6`` for a bigger cloud.
"""
from __future__ import annotations

import math

import numpy as np

from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, Report, RegionState, TimeScheme)
from gpucav.nuclei.options import NucleiConfig, NucleiReport, Nucleus

DESCRIPTION = "cloud of 2 um two-way nuclei above a wall, sin^2 dip to -30 kPa then a rise to 0.5 MPa: wall loads"
P0 = 1.0e5  # [Pa]


def quarter_positions(bubbles: int, cloud_radius: float, spacing: float, height: float, R0: float,
                      seed: int = 13) -> np.ndarray:
    """round(bubbles / 4) points of the ball about (0, 0, height) with x, y >= spacing / 2 (the images in the two
    symmetry planes keep the spacing) and z >= R0, pairwise >= spacing apart (random sequential addition)."""
    rng = np.random.default_rng(seed)
    want = max(1, round(bubbles / 4))
    pts: list[np.ndarray] = []
    tries = 0
    c = np.array([0.0, 0.0, height])
    while len(pts) < want:
        tries += 1
        if tries > 2000 * want:
            raise ValueError(f"bubbles: cannot place {want} nuclei {spacing} m apart in the quarter of radius {cloud_radius} m")
        x = c + rng.uniform(-cloud_radius, cloud_radius, 3)
        x[:2] = np.abs(x[:2])
        if np.linalg.norm(x - c) > cloud_radius or min(x[0], x[1]) < 0.5 * spacing or x[2] < R0:
            continue
        if pts and np.min(np.linalg.norm(np.asarray(pts) - x, axis=1)) < spacing:
            continue
        pts.append(x)
    return np.asarray(pts)


def drive_table(p0: float, dp: float, tau: float, p_rise: float, t_rise: float, t_end: float) -> DrivingPressure:
    """p0 - dp sin^2(pi t / tau) on [0, tau], then p0 + (p_rise - p0) sin^2(pi (t - tau) / (2 t_rise)) up to
    tau + t_rise, p_rise after: tabulated at 200 points per phase (linear in between)."""
    t1 = np.linspace(0.0, tau, 201)
    t2 = np.linspace(tau, tau + t_rise, 201)[1:]
    tt = np.concatenate([t1, t2, [max(t_end, tau + t_rise) * 1.01]])
    pp = np.concatenate([p0 - dp * np.sin(np.pi * t1 / tau) ** 2,
                         p0 + (p_rise - p0) * np.sin(0.5 * np.pi * (t2 - tau) / t_rise) ** 2, [p_rise]])
    return DrivingPressure(kind=DriveKind.TABLE, p0=p0, table_t=tuple(float(v) for v in tt),
                           table_p=tuple(float(v) for v in pp))


def make_case(bubbles: int = 250, R0: float = 2e-6, cloud_radius: float = 232e-6, spacing: float = 20e-6,
              standoff: float = 1.5, dx: float = 40e-6, extent: float = 2.5, dp: float = 0.13e6, tau: float = 1.75e-6,
              p_rise: float = 0.5e6, t_rise: float = 1.75e-6, t_end: float = 5e-6, seed: int = 13, **overrides) -> Case:
    A, h = float(cloud_radius), float(standoff) * float(cloud_radius)
    if not float(standoff) > 1.0:
        raise ValueError(f"standoff: the cloud must clear the wall (standoff > 1 cloud radius), got {standoff}")
    pos = quarter_positions(int(bubbles), A, float(spacing), h, float(R0), int(seed))
    n = max(4, math.ceil(float(extent) * A / float(dx)))
    nz = max(4, math.ceil((h + float(extent) * A) / float(dx)))
    ax = AxisConfig(0.0, n * float(dx), n)
    ff, sym = Boundary.FAR_FIELD, Boundary.SYMMETRY
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),),
        axes=(ax, ax, AxisConfig(0.0, nz * float(dx), nz)), time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=sym, y_lo=sym, z_lo=Boundary.WALL, x_hi=ff, y_hi=ff, z_hi=ff,
                                  far_field_origin=(0.0, 0.0, 0.0)),
        initial=InitialConfig(background=RegionState(0, P0)), report=Report.CLEANING)
    nuclei = NucleiConfig(bubbles=tuple(Nucleus(position=tuple(float(v) for v in x), R0=float(R0)) for x in pos),
                          equilibrium_pressure=P0, gravity=(0.0, 0.0, 0.0), kernel_width=1.5,
                          report=NucleiReport.CLOUD, cloud_center=(0.0, 0.0, h), cloud_radius=A, shells=4)
    case = Case(name="bubble_cloud_near_wall", description=DESCRIPTION,
                time=TimeConfig(t_end=float(t_end), cfl=0.3), output=OutputConfig(samples=400, checkpoints=0, plots=True),
                liquid=LiquidConfig(), driving=drive_table(P0, float(dp), float(tau), float(p_rise), float(t_rise),
                                                           float(t_end)),
                fluid=fluid, nuclei=nuclei)
    return apply_overrides(case, overrides)
