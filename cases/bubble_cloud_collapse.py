"""A spherical cloud of two-way nuclei collapsing under a sin^2 pressure dip (issue 11's cloud case).

``bubbles`` nuclei of R0 (2 um) at least ``spacing`` (20 um) apart in a ball of ``cloud_radius`` (232 um), in
equilibrium at p0 = 0.1 MPa; the pressure at the cloud follows p_inf(t) = p0 - dp sin^2(pi (t - delay) / tau) on
[delay, delay + tau], p0 elsewhere (dp = 0.13 MPa: p_min = -30 kPa, below the Blake threshold; tau = 1.75 us;
delay = 0.5 us).  The run is the octant x, y, z >= 0 of the cloud (three symmetry planes through its centre,
spherical radiation condition on the outer faces at ``extent`` cloud radii, L = 600 um at dx = 40 um): bubbles / 8
nuclei, each at least spacing / 2 from the planes so that the mirror images keep the spacing too.

The far field is not p_inf(t).  The faces sit a transit away from the cloud (L / c = 0.4 us, corners 0.7 us) and
at the drive's time scale the liquid is not compact (k L ~ 1.4): the nominal sin^2 put on the faces arrives at the
centre as a focused standing wave, -93 kPa instead of -30 kPa, 0.18 us late.  So the faces get the
pre-compensated history of ``compensated_drive`` (``compensate``, a 'table' drive, driving.table_t/table_p): the
inverse of the centre response of a sphere of radius a_eff = 1.17 L driven on its surface,
p(0, t) = q(t - T) + T q'(t - T), T = a_eff / c; it leads the cloud by T, hence the delay.  Measured with the
nuclei off (tools/cloud_drive_study.py drive): the centre follows p_inf(t) within 1.1 % of dp (max; rms 0.3 %;
minimum -30.4 kPa at 1.380 us against -30.0 at 1.375) at dx = 40 um, 0.75 % at 20 um.  Away from the centre the
compressible liquid cannot hold one p(t): the field is the spherical wave p(r, t) = c / (2r) int_{t-r/c}^{t+r/c}
p_inf ds (its dip -26.6 kPa at the cloud's edge), which the grid delivers at the nuclei within 1.1 % of dp.

Summary (nuclei.report 'cloud'): per radial shell the mean time of the first collapse after the largest
maximum, R_max and the peak gas pressure there, against the isolated bubble (the Keller-Miksis ODE at
p_enc = p_inf(t), ``reference_*``) and against the same nuclei as interacting bubbles in an incompressible
liquid (``*_interacting``; gpucav/nuclei/cloud_reference.py) each driven by the spherical wave at its distance
(nuclei.reference_driving = p_inf, nuclei.reference_field 'spherical_wave'): both are driven like the grid's
nuclei; and (``*_retarded``, nuclei.retarded_reference) the interacting bubbles with each neighbour's pressure
arriving a travel time d/c late, as the compressible grid carries it: the like-for-like reference (at dx = 40 um
R_max within 0.02 %, collapse times -2.7 / -1.8 / -1.4 % inner -> outer; the incompressible model's inner shell
grows 13 % larger; tests/test_nuclei_cloud.py).  ``--param compensate=false`` puts p_inf(t) itself on the faces
(the focused dip; the references are then not like-for-like).

CPU-small: the defaults (dx = 40 um, 15^3 cells).  GPU: ``--param dx=5e-6`` (116^3 cells, dx / R_max ~ 1) or
``--param dx=10e-6``; ``--param bubbles=2000 --param cloud_radius=464e-6`` for a bigger cloud (delay 1.0 us; its
250 octant nuclei get no ``*_retarded`` keys: that reference runs up to 64 nuclei).
"""
from __future__ import annotations

import math

import numpy as np

from gpucav.cases import apply_overrides
from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, RegionState, TimeScheme)
from gpucav.materials import density_from_pressure, tillotson_water
from gpucav.nuclei.options import NucleiConfig, NucleiReport, Nucleus, ReferenceField

DESCRIPTION = "spherical cloud of 2 um two-way nuclei under a 1.75 us sin^2 dip to -30 kPa: per-shell collapse vs the ODE"
P0 = 1.0e5  # [Pa]
# Effective radius of the cubic far field (half-width L: the faces at L from the cloud centre, the corners at
# sqrt(3) L) as a sphere driven on its surface: a_eff = A_EFF_OVER_L * L.  Measured, not derived: the least-squares
# fit of the sphere's centre response (below) to the centre pressure of one-way runs of this case under the
# nominal far-field drive, 1.171 at dx = 40 um (L = 600 um) and 1.168 at dx = 20 um (L = 580 um); a property of
# the cube and its radiation condition, not of the resolution (tools/cloud_drive_study.py repeats the fit).
A_EFF_OVER_L = 1.17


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


def water_sound_speed(p: float = P0) -> float:
    """c [m/s] of the fluid's Tillotson water at rest at pressure p (the far-field liquid)."""
    m = tillotson_water()
    return float(m.sound_speed(density_from_pressure(m, p), m.e_ref))


def compensated_drive(p0: float, dp: float, tau: float, delay: float, a: float, c: float,
                      step: float = 5e-9) -> tuple[np.ndarray, np.ndarray]:
    """The far-field history (t, p_b) [s, Pa] that makes the centre of a sphere of radius ``a`` (liquid of sound
    speed c, surface under the radiation condition of kernels/fluid/boundary.py) follow the nominal drive
    p_n(t) = p0 - dp sin^2(pi (t - delay) / tau) on [delay, delay + tau], p0 elsewhere.

    Linear acoustics in the sphere: the field regular at the centre, p' = A sin(kr) / (kr), under the radiation
    condition (p' - p_b') (1 - i / (ka)) = rho c u_r at r = a has the centre response
        p'(0) = (1 + i k a) e^(-i k a) p_b'   (k = omega / c),
    in time p'(0, t) = q(t - T) + T q'(t - T) with q = p_b - p0 and T = a / c: the boundary drive arrives a
    transit later and focused (the derivative term: at the 1.75 us dip with a = 700 um, T q' is 0.73 dp).  The
    inverse, q + T q' = p_n'(t + T), is causal once delay >= T (the boundary starts T ahead of the centre); it is
    integrated exactly for p_n' piecewise linear on ``step`` (the sampling error of a 5 ns step on the sin^2 is
    ~3 Pa), out to 14 T after the dip (|q| < 1e-6 dp there), where the table ends at p0 exactly."""
    T = a / c
    if delay < T * (1 - 1e-12):
        raise ValueError(f"delay: the compensated drive needs delay >= a_eff / c = {T:.4g} s (the boundary leads "
                         f"the cloud by one transit), got {delay}")
    t_stop = delay - T + tau + 14.0 * T
    n = int(math.ceil(t_stop / step))
    t = np.arange(n + 1) * step
    s = np.clip((t + T - delay) / tau, 0.0, 1.0)
    g = -dp * np.sin(np.pi * s) ** 2  # p_n'(t + T)
    E = math.exp(-step / T)
    w = 1.0 - T * (1.0 - E) / step
    q = np.zeros_like(t)
    for i in range(n):
        q[i + 1] = E * q[i] + (1.0 - E) * g[i] + (g[i + 1] - g[i]) * w
    q[-1] = 0.0
    return t, p0 + q


def make_case(bubbles: int = 250, R0: float = 2e-6, cloud_radius: float = 232e-6, spacing: float = 20e-6,
              dx: float = 40e-6, extent: float = 2.5, dp: float = 0.13e6, tau: float = 1.75e-6, t_end: float = 6.5e-6,
              delay: float = 0.0, compensate: bool = True, seed: int = 11, **overrides) -> Case:
    pos = octant_positions(int(bubbles), float(cloud_radius), float(spacing), int(seed))
    n = max(4, math.ceil(float(extent) * float(cloud_radius) / float(dx)))
    ax = AxisConfig(0.0, n * float(dx), n)
    # the drive the cloud is to see (the references' p_inf), and the far-field history that delivers it there;
    # delay 0: the first multiple of 0.1 us at or after the sphere model's lead a_eff / c
    a_eff, c = A_EFF_OVER_L * n * float(dx), water_sound_speed(P0)
    if not float(delay) > 0:
        delay = 1e-7 * math.ceil(a_eff / c / 1e-7 - 1e-9)
    nominal = DrivingPressure(kind=DriveKind.SINE_SQUARED, p0=P0, amplitude=-float(dp), t0=float(delay),
                              t1=float(delay) + float(tau))
    far_field = nominal
    if compensate:
        tt, pp = compensated_drive(P0, float(dp), float(tau), float(delay), a_eff, c)
        far_field = DrivingPressure(kind=DriveKind.TABLE, p0=P0, p1=P0, table_t=tuple(float(v) for v in tt),
                                    table_p=tuple(float(v) for v in pp))
    ff, sym = Boundary.FAR_FIELD, Boundary.SYMMETRY
    fluid = FluidConfig(
        geometry=Geometry.THREE_D, materials=(MaterialConfig(name="water"),), axes=(ax, ax, ax),
        time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=sym, y_lo=sym, z_lo=sym, x_hi=ff, y_hi=ff, z_hi=ff, far_field_origin=(0.0, 0.0, 0.0)),
        initial=InitialConfig(background=RegionState(0, P0)))
    nuclei = NucleiConfig(bubbles=tuple(Nucleus(position=tuple(float(v) for v in x), R0=float(R0)) for x in pos),
                          equilibrium_pressure=P0, gravity=(0.0, 0.0, 0.0), kernel_width=1.5,
                          report=NucleiReport.CLOUD, cloud_center=(0.0, 0.0, 0.0), cloud_radius=float(cloud_radius),
                          shells=4, reference_driving=nominal, reference_field=ReferenceField.SPHERICAL_WAVE,
                          retarded_reference=True)
    case = Case(name="bubble_cloud_collapse", description=DESCRIPTION,
                time=TimeConfig(t_end=float(t_end), cfl=0.3), output=OutputConfig(samples=200, checkpoints=0, plots=False),
                liquid=LiquidConfig(),
                driving=far_field,
                fluid=fluid, nuclei=nuclei)
    return apply_overrides(case, overrides)
