"""Warp kernels of the Euler-Lagrange nuclei (installed as gpucav.kernels.nuclei).

One Warp module per fluid float type (``kernels_for(real)``); the nuclei state is
float64 whatever the fluid's type (adaptive sub-steps at rtol ~1e-6 need it), the
fluid arrays ``w``/``q``/``rhs`` are ``real``.  Layouts: ``w``/``q`` as in
gpucav.kernels.fluid (3D only here); the deposited ``field[v, k, j, i]`` (float64,
interior cells) holds v = 0 void fraction alpha, 1 its rate d alpha/dt [1/s],
2..4 the force density the bubbles put on the liquid [N/m^3], 5 d^2 alpha/dt^2 [1/s^2]
(the rate's slope: the 3D sources extrapolate the rate over the flow step; the r-z
kernels leave it 0), 6 the radius density sum_b R_b W_b [1/m^2] (R_b as (3 V_b / 4 pi)^(1/3)
of the deposited volume; the coupled step limit of NucleiSolver.max_dt).

Kernel weights (the same for sampling and deposit): bubble b with centre x_b and
width sigma_b = factor * max(dx_ref, R_b) covers the cells i_a in
[home_a - S_a, home_a + S_a], S_a = min(ceil(3 sigma_b / dx_a), S_max) (the ratio taken
1e-12 relative low: round-off above an integer adds no cell, e.g. on cubic cells
dx_ref = (dx^3)^(1/3) = dx (1 + 6e-16)), with
weight prod_a g_a(i_a) / Z_a, g_a(i) = exp(-(x_a(i) - x_b,a)^2 / (2 sigma_b^2)) at
the cell centre and Z_a = sum of g_a over the stencil, so the weights sum to 1
exactly per bubble (up to round-off).  Stencil cells outside the interior fold back
by one mirror reflection about the face they crossed (walls and symmetry planes;
the image bubble's share lands inside), vector components normal to a mirror flip.
"""
from __future__ import annotations

import functools
from types import SimpleNamespace

import warp as wp

from . import axisym, dynamics, projection

NFIELD = 7  # rows of the deposited field: alpha, d alpha/dt, force density (3), d^2 alpha/dt^2, radius density


@functools.lru_cache(maxsize=None)
def kernels_for(real) -> SimpleNamespace:
    """The nuclei kernels for fluid arrays of one float type (wp.float32 or wp.float64)."""
    ns = SimpleNamespace(real=real, module=f"gpucav_nuclei_{real.__name__}", NFIELD=NFIELD)
    projection.build(real, ns)
    dynamics.build(real, ns)
    return ns


@functools.lru_cache(maxsize=None)
def axisym_kernels_for(real) -> SimpleNamespace:
    """The r-z (axisymmetric ring-kernel) sampling, deposit, sources and confinement (axisym.py), a Warp module
    of its own so that the 3D cases neither compile them nor change the other module's code."""
    ns = SimpleNamespace(real=real, module=f"gpucav_nuclei_rz_{real.__name__}", NFIELD=NFIELD)
    axisym.build(real, ns)
    return ns


__all__ = ["kernels_for", "axisym_kernels_for", "NFIELD", "wp"]
