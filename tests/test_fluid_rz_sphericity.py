"""Sphericity on r-z grids: a spherical pulse and a growing spherical bubble (the fig18 bubble: 10 um air at
1 MPa in Tillotson water at 0.1 MPa) on uniform 3 um cells, 120 um domain, radiation far field about the
centre.  tools/rz_sphericity_study.py has the resolution / boundary / 3D-octant study behind the bounds.
"""
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from gpucav.cases import load_module
from gpucav.fluid.options import AxisConfig, RegionState
from gpucav.fluid.solver import FluidSolver, advance

CELLS, LENGTH = 40, 120e-6  # dx = 3 um, R0 / dx = 3.3


def _solver(single_phase: bool = False):
    case = load_module("fig18_bubble_pressure_field").make_case()
    f = case.fluid
    ax = AxisConfig(0.0, LENGTH, CELLS)
    f = replace(f, axes=(ax, ax), boundaries=replace(f.boundaries, far_field_origin=(0.0, 0.0)))
    if single_phase:  # the same sphere as 1 MPa water: a spherical acoustic pulse, no interface
        b = replace(f.initial.bubbles[0], state=RegionState(0, 1.0e6))
        f = replace(f, materials=f.materials[:1], initial=replace(f.initial, bubbles=(b,)))
    sv = FluidSolver(f, driving=case.driving)
    return sv, sv.initial_state(), case.time.cfl


def _shape(sv) -> dict[str, float]:
    """alpha_gas = 1/2 along the axis (Z, axis column), the z = 0 row (R), rays at 45 / 90 deg from the axis,
    the gas-volume aspect A_V = sqrt(<z^2> / <r^2 / 2>) (1 for a sphere) and R_eq of the gas volume."""
    a = sv.primitives_numpy()["alpha"][1][0]
    g = sv.grid
    r, z = g.centers(0), g.centers(1)

    def cross(x, v):
        k = int(np.argmax(v < 0.5))
        return x[k - 1] + (v[k - 1] - 0.5) / (v[k - 1] - v[k]) * (x[k] - x[k - 1])

    f = RegularGridInterpolator((z, np.concatenate([-r[::-1], r])), np.concatenate([a[:, ::-1], a], axis=1),
                                bounds_error=False, fill_value=None)  # extrapolate below the first centre
    s = np.linspace(0.0, 0.5 * LENGTH, 4000)
    out = {"Z": cross(z, a[:, 0]), "R": cross(r, a[0, :])}
    for deg in (45, 90):
        th = math.radians(deg)
        out[f"R{deg}"] = float(s[int(np.argmax(f(np.stack([s * math.cos(th), s * math.sin(th)], -1)) < 0.5))])
    gv = np.where(a > 1e-3, a, 0.0) * g.cell_volumes()[0]  # not the alpha_min floor of the domain
    rr, zz = np.meshgrid(r, z)
    out["A_V"] = math.sqrt((gv * zz ** 2).sum() / (gv * rr ** 2 / 2).sum())
    out["R_eq"] = (3.0 * gv.sum()) ** (1.0 / 3.0)  # half space: 2 pi sum = (2/3) pi R^3
    return out


def test_rz_spherical_pulse_same_on_axis_and_in_plane():
    """A 1 MPa water sphere (R0 = 10 um) radiating into 0.1 MPa water: the pressure peak along the axis equals
    the one along the z = 0 plane, same cell, amplitude within 4 % at 0.02 us (measured 0.4 %; the
    staircased sphere is one cell rough, the pulse ~4 cells wide).  This checks the axisymmetric terms
    (p / r hoop source, face areas r_f / (r_c dr), axis ghost cells) without an interface."""
    sv, st, _ = _solver(single_phase=True)
    st = advance(sv, st, 0.02e-6, 0.4)
    p = sv.primitives_numpy()["p"][0] - 1e5
    pa, pr = p[:, 0], p[0, :]
    assert np.argmax(pa) == np.argmax(pr)
    assert abs(pa.max() / pr.max() - 1.0) < 0.04


@pytest.fixture(scope="module")
def bubble_shapes():
    sv, st, cfl = _solver()
    out = {}
    for t in (0.5e-6, 1.0e-6):
        st = advance(sv, st, t, cfl)
        out[t] = _shape(sv)
    return out


def test_rz_growing_bubble_spherical_at_half_microsecond(bubble_shapes):
    """At 0.5 us (R_eq 14.9 um, 5 cells): the rays at 45 and 90 deg within 6 % of R_eq (the 3D octant on the
    same cells spreads +-6 % between its axes and diagonals: grid anisotropy), the gas-volume aspect
    within 10 % of 1 (measured 1.06) and the axis extent within 25 % of the in-plane one (measured 1.14;
    the growing axis artifact of test_rz_bubble_axis_spike_known)."""
    m = bubble_shapes[0.5e-6]
    assert 14.0e-6 < m["R_eq"] < 15.8e-6  # Keller-Herring 15.0 um; the fluid's own value 14.87 um
    for k in ("R45", "R90"):
        assert abs(m[k] / m["R_eq"] - 1.0) < 0.06, (k, m)
    assert abs(m["A_V"] - 1.0) < 0.10, m
    assert m["Z"] / m["R"] < 1.25, m


@pytest.mark.xfail(strict=True, reason="known: on coarse r-z cells an alpha spike grows along the axis (Z/R = 1.6 at "
                                       "1 us on 3 um cells; 3D octant on the same cells: 20.2 um on every axis); "
                                       "hot, nearly massless gas of mixed cells, see tools/rz_sphericity_study.py")
def test_rz_bubble_axis_spike_known(bubble_shapes):
    """The bubble at 1 us on 3 um cells should be as round on the axis as the 3D octant is on its axes:
    Z within 15 % of R (3D: axis 20.2 um, ring average ~18.9 um, i.e. +7 %)."""
    m = bubble_shapes[1.0e-6]
    assert m["Z"] / m["R"] < 1.15, m
