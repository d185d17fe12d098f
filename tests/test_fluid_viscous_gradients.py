"""The solver's viscous right-hand side (kernels/fluid/viscous.py: flat arrays, stored cell gradients, one
add_viscous_divergence over all axes) equals its two former versions bit for bit on the CPU:

* tools/visc_legacy_kernel.py (b1e3326: one launch per axis, both cells' tangential gradients recomputed on every
  face), on physical sides only (its one-sided rule on periodic and MPI sides was the error fixed in e971a27);
* tools/visc_stored_kernel.py (c479577: 42c4ac0's stored gradients with e971a27's side kinds, 4D arrays), on
  physical, periodic and MPI-internal sides (the latter faked on one block: the ghost's gradient from the ghost
  values, which the new kernels store first with viscous_halo_gradients).

Tolerance: none (np.array_equal): the kernels do the same floating-point operations in the same order, and
Warp's CPU backend does not reorder or contract them.  The velocity is seeded random in every padded cell,
ghosts included, so the side rules are exercised: the old kernels computed the ghost side's gradient and dropped
it on a physical side, the new one selects the interior cell's.
"""
import sys
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import warp as wp

from test_fluid_helpers import AIR, WATER_TILLOTSON
from gpucav.fluid.options import AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig, RegionState
from gpucav.fluid.solver import FluidSolver
from gpucav.kernels.fluid import kernels_for

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
import visc_legacy_kernel  # noqa: E402
import visc_stored_kernel  # noqa: E402

W, A = replace(WATER_TILLOTSON, viscosity=50.0), replace(AIR, viscosity=1.0)
WALLS = {"1d": BoundaryConfig(x_lo=Boundary.WALL, x_hi=Boundary.FAR_FIELD),
         "planar": BoundaryConfig(x_lo=Boundary.WALL, x_hi=Boundary.WALL, y_lo=Boundary.WALL, y_hi=Boundary.FAR_FIELD),
         "rz": BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.WALL, y_lo=Boundary.WALL, y_hi=Boundary.FAR_FIELD),
         # physical sides only: on periodic (and MPI-internal) sides the former kernel's one-sided rule was the
         # error fixed after it (test_periodic_side_stress_is_translation_invariant below)
         "3d": BoundaryConfig(x_lo=Boundary.WALL, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.WALL,
                              y_hi=Boundary.FAR_FIELD, z_lo=Boundary.WALL, z_hi=Boundary.WALL)}
# a periodic axis in each geometry with one (compared with the stored-gradient kernel of c479577)
PERIODIC = {"1d": BoundaryConfig(x_lo=Boundary.PERIODIC, x_hi=Boundary.PERIODIC),
            "planar": BoundaryConfig(x_lo=Boundary.PERIODIC, x_hi=Boundary.PERIODIC, y_lo=Boundary.WALL,
                                     y_hi=Boundary.FAR_FIELD),
            "rz": BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.WALL, y_lo=Boundary.PERIODIC,
                                 y_hi=Boundary.PERIODIC),
            "3d": BoundaryConfig(x_lo=Boundary.WALL, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.PERIODIC,
                                 y_hi=Boundary.PERIODIC, z_lo=Boundary.PERIODIC, z_hi=Boundary.PERIODIC)}
GEOMETRY = {"1d": Geometry.ONE_D, "planar": Geometry.PLANAR_2D, "rz": Geometry.AXISYMMETRIC, "3d": Geometry.THREE_D}
CELLS = {"1d": (9,), "planar": (6, 5), "rz": (6, 5), "3d": (5, 4, 3)}


def _solver(geometry: str, precision: str, walls: BoundaryConfig):
    """A 2-material viscous solver with random volume fractions and velocities in every padded cell."""
    cells = CELLS[geometry]
    cfg = FluidConfig(geometry=GEOMETRY[geometry], axes=tuple(AxisConfig(0.0, 1e-3 * (1 + 0.3 * a), n)
                                                              for a, n in enumerate(cells)),
                      materials=(W, A), boundaries=walls, viscous=True,
                      initial=InitialConfig(background=RegionState(0, 1e5, None, (0.0,) * len(cells))))
    sv = FluidSolver(cfg, precision=precision)
    sv.update_primitives(sv.initial_state().q, 0.0)
    w = sv.w.numpy()
    rng = np.random.default_rng(3)
    n, d = sv.nmat, sv.dim
    w[:n] = rng.uniform(0.2, 0.8, w[:n].shape)  # mixed cells: both viscosities enter the face viscosity
    w[2 * n:2 * n + d] = rng.uniform(-20.0, 20.0, w[2 * n:2 * n + d].shape)
    sv.w.assign(w.astype(sv.np_real))
    return sv


def _old_namespace(sv, module, tag):
    ns = SimpleNamespace(real=sv.real, N=sv.nmat, D=sv.dim, vec3r=kernels_for(sv.real).vec3r,
                         module=f"gpucav_visc_{tag}_{sv.real.__name__}_n{sv.nmat}_d{sv.dim}")
    module.build(sv.real, ns)
    return ns


def legacy_rhs(sv):
    """The b1e3326 kernel: one launch per axis."""
    old, g = _old_namespace(sv, visc_legacy_kernel, "legacy"), sv.grid
    rhs = wp.zeros_like(sv.rhs)
    for ax in range(sv.dim):
        wp.launch(old.add_viscous_divergence, dim=g.interior_shape, device=sv.device,
                  inputs=[sv.w, sv.visc, ax, sv.axisymmetric, g.cells[ax], *sv.faces, *g.halos], outputs=[rhs])
    return rhs.numpy()


def stored_rhs(sv):
    """The c479577 kernels: stored gradients on 4D arrays, the MPI ghost's gradient computed on its face."""
    old, g = _old_namespace(sv, visc_stored_kernel, "stored"), sv.grid
    rhs, grad = wp.zeros_like(sv.rhs), wp.zeros_like(sv.visc_grad)
    wp.launch(old.viscous_cell_gradients, dim=g.interior_shape, device=sv.device,
              inputs=[sv.w, *sv.faces, *g.halos], outputs=[grad])
    cells = (tuple(g.cells) + (1, 1, 1))[:3]
    wp.launch(old.add_viscous_divergence, dim=g.interior_shape, device=sv.device,
              inputs=[sv.w, sv.visc, grad, sv.axisymmetric, *cells, sv.open_sides, sv.wrap_sides, *sv.faces, *g.halos],
              outputs=[rhs])
    return rhs.numpy()


def new_rhs(sv):
    """The solver's path (FluidSolver._extra_rhs)."""
    assert sv._extra_rhs(None, 0.0)
    return sv.rhs.numpy().copy()


def _assert_nonzero_and_equal(sv, old, new):
    n, d = sv.nmat, sv.dim
    rows = slice(3 * n, 3 * n + d + 1)  # momentum and energy: the rows the viscous terms touch
    # not a comparison of zeros: every interior cell has a stress in every row (ghost rows stay zero)
    assert np.count_nonzero(old[rows]) == (d + 1) * sv.grid.cell_count
    assert np.array_equal(old, new)


@pytest.mark.parametrize("geometry,precision", [("1d", "float64"), ("planar", "float64"), ("rz", "float64"),
                                                ("3d", "float64"), ("3d", "float32")])
def test_stored_gradients_equal_the_per_axis_kernel_bitwise(geometry, precision):
    sv = _solver(geometry, precision, WALLS[geometry])
    old = legacy_rhs(sv)
    new = new_rhs(sv)
    _assert_nonzero_and_equal(sv, old, new)
    assert np.array_equal(stored_rhs(sv), new)
    assert sv.visc_grad.shape == (sv.dim ** 2,) + tuple(sv.grid.array_shape)


@pytest.mark.parametrize("geometry,precision", [("1d", "float64"), ("planar", "float64"), ("rz", "float64"),
                                                ("3d", "float64"), ("3d", "float32")])
def test_periodic_and_mpi_sides_equal_the_stored_kernel_bitwise(geometry, precision):
    """Periodic sides (the image's stored gradient, an index shift in the new kernel) and MPI-internal sides:
    faked on one block by marking every non-periodic side open, so that the ghost (here wall-mirrored or
    far-field values, random velocities) counts as the far block's cell, whose gradient the old kernel computed on
    each face from the ghost values and the new one stores first (viscous_halo_gradients)."""
    sv = _solver(geometry, precision, PERIODIC[geometry])
    assert sv.wrap_sides != 0
    old = stored_rhs(sv)
    _assert_nonzero_and_equal(sv, old, new_rhs(sv))
    sv.open_sides = ((1 << (2 * sv.dim)) - 1) & ~sv.wrap_sides
    if sv.open_sides == 0:
        return  # 1D: its only axis is periodic
    old_open = stored_rhs(sv)
    assert not np.array_equal(old_open, old)  # the open sides' rule differs from the physical one
    _assert_nonzero_and_equal(sv, old_open, new_rhs(sv))


@pytest.mark.parametrize("precision", ["float64"])
def test_periodic_side_stress_is_translation_invariant(precision):
    """On a periodic axis every cell is an interior cell: shifting a periodic velocity field by one cell along it
    shifts the viscous right-hand side by one cell.  The former one-sided rule (only the interior cell's tangential
    gradients on the first and last faces, meant for physical walls) broke this in the cells next to the periodic
    sides (~25 % of the local viscous force on a Taylor-Green field, review-s8).  Tolerance 1e-12 of the largest
    value: the same arithmetic on the same neighbour values; only the uniform axis' coordinates differ by round-off
    between positions."""
    cells = (4, 6, 3)
    walls = BoundaryConfig(x_lo=Boundary.WALL, x_hi=Boundary.WALL, y_lo=Boundary.PERIODIC, y_hi=Boundary.PERIODIC,
                           z_lo=Boundary.WALL, z_hi=Boundary.WALL)
    cfg = FluidConfig(geometry=Geometry.THREE_D, axes=(AxisConfig(0.0, 1e-3, cells[0]), AxisConfig(0.0, 1.2e-3, cells[1]),
                                                       AxisConfig(0.0, 0.9e-3, cells[2])),
                      materials=(W,), boundaries=walls, viscous=True,
                      initial=InitialConfig(background=RegionState(0, 1e5, None, (0.0, 0.0, 0.0))))
    sv = FluidSolver(cfg, precision=precision)
    assert (sv.wrap_sides, sv.open_sides) == (0b1100, 0)  # y_lo and y_hi: this block's own periodic image
    sv.update_primitives(sv.initial_state().q, 0.0)
    g = sv.grid
    hx, hy, hz = g.halos
    inner = (slice(hz, hz + cells[2]), slice(hy, hy + cells[1]), slice(hx, hx + cells[0]))
    rng = np.random.default_rng(5)
    w0 = sv.w.numpy()
    u = rng.uniform(-20.0, 20.0, (3,) + w0.shape[1:])

    def rhs_of(vel):
        w = w0.copy()
        w[(slice(2, 5),) + inner] = vel[(slice(None),) + inner]
        sv.w.assign(w)
        sv.boundaries.fill(sv.w, 0.0)  # periodic ghosts copy the far side; walls mirror
        assert sv._extra_rhs(None, 0.0)
        return sv.rhs.numpy()[(slice(3, 7),) + inner].copy()  # (numpy() of a CPU array is a view)

    a = rhs_of(u)
    shifted = u.copy()
    shifted[(slice(None),) + inner] = np.roll(u[(slice(None),) + inner], 1, axis=2)  # one cell along y
    b = rhs_of(shifted)
    scale = np.abs(a).max()
    assert scale > 0
    assert np.abs(np.roll(a, 1, axis=2) - b).max() <= 1e-12 * scale
