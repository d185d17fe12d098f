"""Surface quadrature and the fluid sampling kernel: a linear pressure gives F = -V grad p exactly (1e-6)."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
import warp as wp

from gpucav.grid import Grid
from gpucav.particles.coupling import FluidCoupling
from gpucav.particles.rigid import (ContactParams, RigidBodies, mass_properties, quat_from_rotvec,
                                    quat_to_matrix)
from gpucav.particles.surface import integrate, probe_plan, surface_quadrature

GRAD = np.array([3.0e9, -2.0e9, 5.0e9])  # grad p [Pa/m]


@pytest.mark.parametrize("shape,geometry", [("cube", "3d"), ("sphere", "3d"), ("cube", "2d_planar"),
                                            ("sphere", "2d_planar"), ("sphere", "2d_axisymmetric")])
def test_linear_pressure_integrates_to_minus_volume_times_gradient(shape, geometry):
    """Analytic p = p0 + g . x at the probes (extrapolated to the surface, exact for linear p): F = -V g and
    no moment about the centre, to 1e-6 relative (quadrature exact for this degree; round-off ~1e-15)."""
    a = 13e-6
    s = surface_quadrature(shape, a, geometry, n=4)
    V = mass_properties(shape, a, 1.0, geometry).volume
    g = GRAD.copy()
    X = np.array([2e-6, 7e-6, 9e-6])
    R = np.eye(3)
    if geometry == "2d_planar":
        g[2], X[2] = 0.0, 0.0
        R = quat_to_matrix(quat_from_rotvec([0, 0, 0.4]))
    elif geometry == "3d":
        R = quat_to_matrix(quat_from_rotvec([0.3, -0.2, 0.5]))
    else:
        g[0] = g[2] = 0.0
        X[0] = X[2] = 0.0
    plan = probe_plan(s, X, R, 0.5e-6, geometry=geometry, wall=None)
    p = 1e5 + plan.probes @ g
    F, M = integrate(plan, s, X, p, geometry=geometry)
    scale = V * np.linalg.norm(g)
    assert np.abs(F + V * g).max() < 1e-6 * scale
    assert np.abs(M).max() < 1e-6 * scale * a


def test_sampling_kernel_linear_field_on_a_stretched_grid():
    """The Warp probe kernel on a stretched 3D grid holding p = p0 + g . x and u = A x (multilinear
    interpolation is exact for linear fields): the rotated cube's force is -V g to 1e-6 and the sampled
    velocity gradient equals A to 1e-9."""
    faces = (np.linspace(-20e-6, 20e-6, 17), np.geomspace(1, 3, 15) * 1e-5 - 2.2e-5, np.linspace(0, 30e-6, 13))
    grid = Grid(faces, "3d")
    nmat, dim = 1, 3
    c = [0.5 * (grid.padded_faces[a][1:] + grid.padded_faces[a][:-1]) for a in range(3)]
    Z, Y, Xc = np.meshgrid(c[2], c[1], c[0], indexing="ij")
    A = np.array([[1.0, 2.0, 0.0], [0.5, -1.0, 3.0], [0.0, 1.5, 0.2]]) * 1e5
    w = np.zeros((2 * nmat + dim + 1,) + grid.array_shape)
    w[0], w[1] = 1.0, 1000.0
    for r in range(3):
        w[2 + r] = A[r, 0] * Xc + A[r, 1] * Y + A[r, 2] * Z
    w[5] = 1e5 + GRAD[0] * Xc + GRAD[1] * Y + GRAD[2] * Z
    view = SimpleNamespace(grid=grid, device="cpu", real=wp.float64, nmat=nmat, dim=dim, nvar=3 * nmat + dim + 1,
                           nprim=w.shape[0], w=wp.array(w, dtype=wp.float64, device="cpu"), mat=None, source=None)
    a = 8e-6
    s = surface_quadrature("cube", a, "3d", n=3)
    cp = FluidCoupling(view, [s], ["cube"], geometry="3d", penalty_time=1e-9, wall_axis=2, wall_position=None)
    props = mass_properties("cube", a, 2500.0)
    rb = RigidBodies([props], [[1e-6, -2e-6, 14e-6]], [[0, 0, 0]], quat_from_rotvec([0.2, 0.3, -0.4])[None],
                     [[0, 0, 0]], contact=None)
    F, M = cp.forces(rb)
    scale = props.volume * np.linalg.norm(GRAD)
    assert np.abs(F[0] + props.volume * GRAD).max() < 1e-6 * scale
    assert np.abs(M[0]).max() < 1e-6 * scale * a
    _, _, G = cp.sample(np.array([[1e-6, 2e-6, 10e-6], [-5e-6, -1e-6, 20e-6]]))
    assert np.abs(G - A).max() < 1e-9 * np.abs(A).max()
