"""Where the Brinkman-forced body's no-slip surface sits: a flat forced wall in plane Couette flow.

2D planar, x periodic (4 cells), y in [0, 16 h]: a box body fills y < y_w (the forcing of
gpucav/particles/coupling.py, chi = clamp(1/2 - d/h - inset, 0, 1)), the top wall slides at U (Mach 0.01),
mu = 1 Pa s, rho = 1000 kg/m^3, h = 10 um, eta = the first viscous CFL-0.4 step (the coupling's default:
nu eta / h^2 = 1/15).  The steady profile is u = G' (y - y_eff); y_w - y_eff is the depth of the no-slip
surface below the nominal one, measured at 8 positions of y_w in its cell (y_w = 4 h + k h / 8) and
averaged (a curved body's surface meets every position).  Run to 1.5 H^2 / nu (the slowest mode decays as
exp(-pi^2 nu t / H^2): ~4e-7 left); the fit uses the cells from y_w + 3 h to H - 2 h.

Measured (CPU, float64): inset 1/2 (the default, INSET_INERTIAL): depths 0.669 0.765 0.869 0.978 1.092 0.587
0.543 0.589 h, mean 0.761 h -- not the half cell assumed before; inset 0: mean 0.261 h (the depth moves
with the inset one for one); INSET_VISCOUS = -0.26: -0.216 -0.165 -0.084 0.013 0.117 0.227 0.234 -0.184 h,
mean -0.007 h.  With eta / 4 (nu eta / h^2 = 1/60) and inset 1/2: 0.548 0.664 0.782 0.903 1.024 0.292
0.341 0.438 h, mean 0.624 h: the depth is ~ h/2 + 1.06 sqrt(nu eta) (the Brinkman penetration).  This is
what put O'Neill's sphere at 10 cells per radius 12 % (force) and 21 % (torque) low
(tests/test_particles_oneill.py).
"""
import math

import numpy as np
import pytest

from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig, Layer,
                                  MaterialConfig, RegionState, SlidingWall)
from gpucav.fluid.solver import FluidSolver
from gpucav.materials import Eos
from gpucav.particles.coupling import INSET_INERTIAL, INSET_VISCOUS, FluidCoupling
from gpucav.particles.surface import surface_quadrature


def no_slip_depth(yw_cells: float, inset: float, n: int = 16, t_visc: float = 1.5, cfl: float = 0.4) -> float:
    """Depth of the steady Couette profile's zero below the forced wall's nominal surface y_w, in cells."""
    mu, rho, p0, h = 1.0, 1000.0, 1.0e5, 1e-5
    H, yw = n * h, yw_cells * h
    U = 0.01 * math.sqrt(1.4 * p0 / rho)
    G = U / (H - yw)
    liquid = MaterialConfig(name="liquid", eos=Eos.STIFFENED_GAS, gamma=1.4, p_inf=0.0, viscosity=mu)
    layers = tuple(Layer(axis=1, lo=k * h, hi=(k + 1) * h,
                         state=RegionState(0, p0, rho, (max(G * ((k + 0.5) * h - yw), 0.0), 0.0, 0.0)))
                   for k in range(n))
    ns = Boundary.NO_SLIP_WALL
    cfg = FluidConfig(geometry=Geometry.PLANAR_2D, materials=(liquid,), viscous=True,
                      axes=(AxisConfig(0.0, 4 * h, 4), AxisConfig(0.0, H, n)),
                      boundaries=BoundaryConfig(x_lo=Boundary.PERIODIC, x_hi=Boundary.PERIODIC, y_lo=ns, y_hi=ns,
                                                sliding_walls=(SlidingWall("y_hi", (U, 0.0)),)),
                      initial=InitialConfig(background=RegionState(0, p0, rho), layers=layers))
    fs = FluidSolver(cfg, device="cpu")
    st, sp = fs.initial_state(), fs.new_state()
    eta = fs.max_dt(cfl)
    cp = FluidCoupling(fs, [surface_quadrature("cube", 2 * yw, "2d_planar", 2)], ["cube"], geometry="2d_planar",
                       penalty_time=eta, viscosities=[mu], viscous=True, wall_axis=1, wall_position=0.0, inset=inset)
    tab = np.zeros((1, 22))
    tab[0, 9] = tab[0, 13] = tab[0, 17] = 1.0  # identity rotation
    tab[0, 19], tab[0, 20], tab[0, 21] = 1.0, yw, 1e30  # a box centred on y = 0: the slab y < y_w
    cp.table.assign(tab)
    cp.install()
    t, T = 0.0, t_visc * H * H * rho / mu
    while t < T:
        dt = min(fs.max_dt(cfl), eta)
        fs.step(st, sp, dt)
        st, sp = sp, st
        t += dt
    hal = fs.grid.halos
    u = fs.w.numpy()[2, 0, hal[1]:hal[1] + n, hal[0]]
    y = (np.arange(n) + 0.5) * h
    sel = (y > yw + 3 * h) & (y < H - 2 * h)
    slope, icpt = np.polyfit(y[sel], u[sel], 1)
    return (yw + icpt / slope) / h


@pytest.mark.slow
def test_brinkman_wall_no_slip_depth():
    """The mean depth over 8 positions of the surface in its cell: 0.76 h with INSET_INERTIAL (between 0.6 and
    0.9 h: the half cell the O'Neill test assumed before is outside), within 0.1 h of 0 with INSET_VISCOUS (0.1 h:
    1 % of O'Neill's force at 10 cells per radius).  ~2 min on the CPU."""
    phases = 4.0 + np.arange(8) / 8
    old = np.array([no_slip_depth(p, INSET_INERTIAL) for p in phases])
    assert 0.6 < old.mean() < 0.9, old
    assert old.min() > 0.5 and old.max() < 1.15, old  # each position: 0.54 to 1.09 h measured
    new = np.array([no_slip_depth(p, INSET_VISCOUS) for p in phases])
    assert abs(new.mean()) < 0.1, new


def test_inset_option_input_checks():
    """particles.coupling.inset: default INSET_INERTIAL (no case changes), outside [-1, 1] refused, naming the field."""
    from gpucav.config import Case
    from gpucav.particles.options import CouplingConfig
    from gpucav.schema import from_dict
    assert CouplingConfig().inset == INSET_INERTIAL == 0.5
    fluid = {"geometry": "2d_planar", "axes": [{"lo": -1e-4, "hi": 1e-4, "cells": 8}, {"lo": 0.0, "hi": 1e-4, "cells": 4}]}
    body = {"position": [0.0, 6.5e-6, 0.0]}
    ok = from_dict(Case, {"fluid": fluid, "particles": {"bodies": [body], "coupling": {"inset": INSET_VISCOUS}}})
    assert not any("inset" in p for p in ok.validate()) and ok.particles.coupling.inset == INSET_VISCOUS
    bad = from_dict(Case, {"fluid": fluid, "particles": {"bodies": [body], "coupling": {"inset": 2.0}}})
    assert any("particles.coupling.inset" in p for p in bad.validate())
