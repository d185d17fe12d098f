"""Fluid -> body force through the Brinkman-forced immersed sphere: a fixed sphere in uniformly accelerating
liquid feels F = (1 + C_m) rho V a = 1.5 rho V a (pressure gradient plus added mass, C_m = 1/2)."""
import math

import numpy as np
import pytest
import warp as wp

from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  Limiter, MaterialConfig, RegionState)
from gpucav.fluid.solver import FluidSolver
from gpucav.particles.coupling import FluidCoupling
from gpucav.particles.rigid import RigidBodies, mass_properties
from gpucav.particles.surface import surface_quadrature


@wp.kernel
def _accelerate(w: wp.array4d(dtype=wp.float64), a: wp.float64, rhs: wp.array4d(dtype=wp.float64)):
    """Uniform body force rho a along the axis (z) on one material: momentum row 4, energy row 5."""
    k, j, i = wp.tid()
    j = j + 2
    i = i + 2
    rho = w[0, k, j, i] * w[1, k, j, i]
    rhs[4, k, j, i] = rhs[4, k, j, i] + rho * a
    rhs[5, k, j, i] = rhs[5, k, j, i] + rho * a * w[3, k, j, i]


def accelerating_sphere_force(cells_per_radius: int, device: str = "cpu") -> float:
    """Measured pressure force on a fixed R = 10 um sphere (r-z grid, half-width 6 R) in Tillotson water
    accelerated by a uniform body force a = 5e6 m/s^2 for 12 R/c, over rho V a (time mean of the last 40 %).

    The body force accelerates the liquid without a far-field pressure gradient, so the pressure on the
    sphere carries the added-mass part C_m rho V a only; a real pressure-driven acceleration adds the exact
    -V grad p = rho V a (test_particles_surface), hence F = (1 + C_m) rho V a.  low_mach is on: without the
    Thornber correction the upwind dissipation (~ c h) acts like a viscosity and adds a growing Basset force.
    """
    R, A = 10e-6, 5e6
    L = 6 * R
    cfg = FluidConfig(geometry=Geometry.AXISYMMETRIC, materials=(MaterialConfig(name="water"),),
                      axes=(AxisConfig(0.0, L, 6 * cells_per_radius), AxisConfig(-L, L, 12 * cells_per_radius)),
                      boundaries=BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.EXTRAPOLATION,
                                                y_lo=Boundary.EXTRAPOLATION, y_hi=Boundary.EXTRAPOLATION),
                      initial=InitialConfig(background=RegionState(0, 1e5)), limiter=Limiter.MINMOD, low_mach=True)
    fs = FluidSolver(cfg, device=device)
    st, sp = fs.initial_state(), fs.new_state()
    fs.source = lambda fl, q, w, t, rhs: wp.launch(_accelerate, dim=fl.grid.interior_shape, device=fl.device,
                                                   inputs=[w, wp.float64(A)], outputs=[rhs])
    eta = fs.max_dt(0.4)
    s = surface_quadrature("sphere", 2 * R, "2d_axisymmetric", 8)
    cp = FluidCoupling(fs, [s], ["sphere"], geometry="2d_axisymmetric", penalty_time=eta, wall_axis=1,
                       wall_position=None)
    rb = RigidBodies([mass_properties("sphere", 2 * R, 2500.0, "2d_axisymmetric")], [[0, 0, 0]], [[0, 0, 0]],
                     [[1, 0, 0, 0]], [[0, 0, 0]], contact=None)
    cp.update_bodies(rb)
    cp.install()
    V = 4.0 / 3.0 * math.pi * R ** 3
    T = 12 * R / 1500.0
    t, n, hist = 0.0, 0, []
    while t < T:
        dt = min(fs.max_dt(0.4), eta)
        fs.step(st, sp, dt)
        st, sp = sp, st
        t, n = t + dt, n + 1
        if t > 0.6 * T and n % 5 == 0:
            hist.append(cp.forces(rb)[0][0, 1] / (1000.0 * V * A))
    return float(np.mean(hist))


def test_fixed_sphere_in_accelerating_liquid_coarse():
    """Coarse CPU grid, 6 cells per radius: 1 + C_m within 5 % of 1.5 (measured 1.454, C_m = 0.454)."""
    cm = accelerating_sphere_force(6)
    assert abs((1.0 + cm) - 1.5) < 0.05 * 1.5
    assert 0.4 < cm < 0.6  # the added-mass part on its own within 20 % of 1/2


@pytest.mark.gpu
def test_fixed_sphere_in_accelerating_liquid_fine():
    """16 cells per radius on CUDA: 1 + C_m within 3 % of 1.5."""
    if not wp.is_cuda_available():
        pytest.skip("needs CUDA")
    cm = accelerating_sphere_force(16, device="cuda:0")
    assert abs((1.0 + cm) - 1.5) < 0.03 * 1.5
