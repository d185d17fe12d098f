"""Nuclei on an r-z grid (gpucav/nuclei/axisym.py, kernels/nuclei/axisym.py): 3D points, ring-kernel exchange.

Deposit exact to round-off and bitwise repeatable, sampling of linear 3D fields, and one off-axis two-way nucleus
(a ring on the grid) against the Keller-Herring ODE: with the ring self-correction it follows the ODE, without it
the collapse is late by ~2.5 %.
"""
from __future__ import annotations

import numpy as np
import pytest
import warp as wp

from gpucav.config import Case, DriveKind, DrivingPressure, LiquidConfig, OutputConfig, TimeConfig
from gpucav.device import select
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, RegionState, TimeScheme)
from gpucav.grid import Grid
from gpucav.nuclei.axisym import AxisymmetricNucleiSolver, RzGridInfo
from gpucav.nuclei.options import NucleiConfig, Nucleus
from gpucav.nuclei.solver import LiquidProps
from gpucav.simulation import build_simulation

WATER = LiquidProps(rho=1000.0, c=1500.0, mu=1e-3, sigma=0.0728, pv=2340.0)
NR, NZ, DR = 10, 20, 1e-4
KINDS = {"x_lo": "axis", "x_hi": "far_field", "y_lo": "nozzle", "y_hi": "no_slip_wall", "z_lo": "extrapolation",
         "z_hi": "extrapolation"}


def _grid():
    grid = Grid((np.linspace(0, NR * DR, NR + 1), np.linspace(0, NZ * DR, NZ + 1)), "2d_axisymmetric")
    return RzGridInfo.from_rz_grid(grid, KINDS)


def _solver(seed=1, n=50):
    g = _grid()
    s = AxisymmetricNucleiSolver(NucleiConfig(kernel_width=1.5), WATER, g, capacity=n + 4)
    rng = np.random.default_rng(seed)
    r, ph, z = rng.uniform(0, NR * DR, n), rng.uniform(0, 2 * np.pi, n), rng.uniform(0, NZ * DR, n)
    r[:3], z[:3] = [0.0, 0.99 * NR * DR, 0.3 * DR], [0.5 * NZ * DR, 0.2 * DR, 0.99 * NZ * DR]  # axis, outer r, faces
    pos = np.stack([r * np.cos(ph), r * np.sin(ph), z], 1)
    R0 = rng.uniform(5e-6, 150e-6, n)  # up to 1.5 dr: sigma follows R for the big ones
    s.add(pos, R0, rng.normal(0.0, 1.0, (n, 3)), np.full(n, 1e5))
    rd = s.Rd.numpy()
    rd[:n] = rng.normal(0.0, 10.0, n)
    s.Rd.assign(rd)
    return s, g, pos, R0


def test_rz_deposit_is_exact_and_repeats_bitwise():
    # sum over annular cells of alpha * 2 pi r dr dz = sum 4/3 pi R^3 (every weight set is renormalised per bubble,
    # the outer and axial faces fold back): round-off only (1e-12: ~1e3 float64 products and sums); volume rate
    # likewise; a second solver gives a bitwise-equal field
    s, g, pos, R0 = _solver()
    s.deposit()
    f = s.field.numpy()
    vol = g.cell_volumes()
    V = (4.0 / 3.0 * np.pi * R0**3).sum()
    Q = (4.0 * np.pi * R0**2 * s.Rd.numpy()[:len(R0)]).sum()
    assert abs((f[0] * vol).sum() - V) / V < 1e-12
    assert abs((f[1] * vol).sum() - Q) / abs(Q) < 1e-12
    # row 6, the radius density of the step limit, sums to sum R_b the same way
    assert abs((f[6] * vol).sum() - R0.sum()) / R0.sum() < 1e-12
    # row 4 (third slip component) and row 5 (the volume-rate slope, extrapolated in 3D only) stay 0 in r-z
    assert f.shape == (7, 1, NZ, NR) and np.all(f[4] == 0.0) and np.all(f[5] == 0.0)
    s2, *_ = _solver()
    s2.deposit()
    assert np.array_equal(f, s2.field.numpy())


def _padded(h=2):
    """Cell-centre coordinates of the padded r-z arrays (ghosts included: r < 0 mirrors the axis)."""
    rc = (np.arange(-h, NR + h) + 0.5) * DR
    zc = (np.arange(-h, NZ + h) + 0.5) * DR
    return rc, zc


def test_rz_sampling_of_linear_3d_fields():
    # 3D fields u = (a x, a y, U) (u_r = a r) and p = p0 + G z: their Gaussian averages about a nucleus are the
    # values at its centre, u = (a x_b, a y_b, U), p = p0 + G z_b, grad p = (0, 0, G).  The ring weights (I1 for the
    # radial component) reproduce them up to the cell-centre quadrature of the azimuthal average: measured 0.25 %
    # on u_r at sigma = 1.5 dr, bound 1 %; u_z and grad p (central differences of a linear p) exact; a nucleus on the
    # axis sees no radial velocity (I1(0) = 0) exactly
    s, g, pos, R0 = _solver()
    h = 2
    rc, zc = _padded(h)
    w = np.zeros((5, 1, NZ + 2 * h, NR + 2 * h))
    a, U, p0, G = 2.0e3, 3.0, 1e5, 1e8
    w[0], w[1] = 1.0, 1000.0
    w[2, 0] = a * rc[None, :]
    w[3, 0] = U
    w[4, 0] = p0 + G * zc[:, None]
    s.sample(wp.array(w, dtype=wp.float64, device="cpu"), 1)
    n = len(R0)
    p, u, gp = s.p_new.numpy()[:n], s.u_s.numpy()[:n], s.gp_s.numpy()[:n]
    r = np.hypot(pos[:, 0], pos[:, 1])
    sig = 1.5 * np.maximum(DR, R0)
    # no fold at the axis (the ring kernel covers r >= 0): only the outer radius and the axial faces are kept away
    inner = (r < NR * DR - 3 * sig) & (pos[:, 2] > 3 * sig) & (pos[:, 2] < NZ * DR - 3 * sig)
    assert inner.sum() >= 5
    ur_exp = a * pos[inner, :2]
    assert np.max(np.abs(u[inner, :2] - ur_exp)) / np.max(np.abs(ur_exp)) < 0.01
    assert np.max(np.abs(u[inner, 2] - U)) < 1e-6 * U
    # p: the stencil is cut at 3 sigma about the home cell, not about z_b, so its mean sits off z_b by a small part
    # of a cell (measured 0.015 G dz at most); bound 0.05 G dz
    assert np.max(np.abs(p[inner] - (p0 + G * pos[inner, 2]))) < 0.05 * G * DR
    assert np.max(np.abs(gp[inner, 2] - G)) < 1e-6 * G and np.max(np.abs(gp[inner, :2])) < 1e-3 * G
    assert u[0, 0] == 0.0 and u[0, 1] == 0.0  # nucleus 0 sits on the axis


R_MAX = 25.7e-6  # R_max of the Fig. 2 bubble (tests/golden/fig02_spherical_bubble.json) [m]


def _single_nucleus_case(r_b: float, correction: bool, dx: float) -> Case:
    n = 12
    fluid = FluidConfig(
        geometry=Geometry.AXISYMMETRIC, materials=(MaterialConfig(name="water"),),
        axes=(AxisConfig(0.0, n * dx, n), AxisConfig(-n * dx, n * dx, 2 * n)), time_scheme=TimeScheme.SSP_RK2,
        boundaries=BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.FAR_FIELD,
                                  y_hi=Boundary.FAR_FIELD, far_field_origin=(0.0, 0.0)),
        initial=InitialConfig(background=RegionState(0, 1.0e5)))
    nuc = NucleiConfig(bubbles=(Nucleus(position=(r_b, 0.0, 0.0), R0=10e-6, equilibrium_pressure=1.0e6),),
                       move=False, gravity=(0.0, 0.0, 0.0), reference_ode=True, kernel_width=1.5,
                       self_correction=correction)
    return Case(name="rz_single_nucleus", time=TimeConfig(t_end=7e-6, cfl=0.4),
                output=OutputConfig(samples=20, checkpoints=0, plots=False), liquid=LiquidConfig(),
                driving=DrivingPressure(kind=DriveKind.CONSTANT, p0=1.0e5), fluid=fluid, nuclei=nuc).checked()


def test_rz_off_axis_nucleus_follows_the_ode_with_the_ring_correction():
    # The Fig. 2 bubble (10 um at 1 MPa in 0.1 MPa water) as one two-way nucleus 6 cells off the axis on dx = 2 R_max
    # cells: on the grid a ring of radius 12 R_max.  With the ring self-correction (kernels/nuclei/axisym.py:
    # correct_pressure_rz) it follows the Keller-Herring ODE: measured R_max -0.9 %, t_min -0.6 %, R_min +2.7 %;
    # bounds 3 % / 1.5 % / 5 % (R_max and R_min those of the 3D octant test; t_min tighter, as the check of the
    # ring correction: without it, or with the 3D point formula, the ring's own field delays the collapse,
    # measured +2.5 %).  On the axis the same grid gives -1.4 % / -0.4 % / +4.6 %.
    dx = 2.0 * R_MAX
    sim = build_simulation(_single_nucleus_case(6 * dx, True, dx), select("cpu"))
    sim.advance()
    s = sim.summary()
    assert abs(s["R_max_error"][0]) < 0.03, s["R_max_error"]
    assert abs(s["t_min_error"][0]) < 0.015, s["t_min_error"]
    assert abs(s["R_min_error"][0]) < 0.05, s["R_min_error"]
    assert s["nuclei_removed"][0] == 0 and s["nuclei_cap_hits"][0] == 0


@pytest.mark.slow
def test_rz_off_axis_nucleus_without_the_correction_is_late():
    # the counterpart of the test above (why its t_min bound is 1.5 %): no self-correction, measured t_min +2.5 %
    dx = 2.0 * R_MAX
    sim = build_simulation(_single_nucleus_case(6 * dx, False, dx), select("cpu"))
    sim.advance()
    assert sim.summary()["t_min_error"][0] > 0.015
