"""A sphere resting on the wall in a linear shear flow against O'Neill (1968, the paper's ref. 84).

Stokes flow u = G z over a sphere of radius a touching the wall z = 0: drag F = 1.7009 * 6 pi mu a^2 G along
the flow and torque T = 0.944 * 4 pi mu a^3 G about the sphere's centre (turning its top downstream).

Set-up (the issue's formulation): the shear flow is a plane Couette flow between the no-slip wall and a
sliding top wall at height H (fluid.boundaries.sliding_walls), periodic along x, mirror planes y = 0 and
y = W (a y-periodic row of spheres 2 W apart, the half computed), started from the undisturbed profile;
a liquid of water's density with mu = 1 Pa s and its sound speed lowered to 11.8 m/s, so that the top
wall's Mach number is 0.01 and Re = G a^2 / nu ~ 1e-3 (Stokes); the sphere (radius 100 um) is held by
the Brinkman forcing (gpucav/particles/coupling.py) with its ramp inset INSET_VISCOUS.  Both load measures
are checked:

* ``penalty``: the reaction of the Brinkman forcing summed over the cells -- exact momentum balance of the
  discrete flow in a steady state.
* ``surface``: the traction from probes one and two cells outside the surface, extrapolated to it
  (what moves the bodies by default); the linear extrapolation of a stress that decays like r^-2 to r^-3
  from r = a + h and a + 2h reads 16-27 % low at 4 cells per radius (2 (1 + h/a)^-n - (1 + 2h/a)^-n), so it
  is checked with a looser tolerance and for convergence.

Why INSET_VISCOUS: with the default inset 1/2 (chi from 0 on the nominal surface to 1 one cell in) the
no-slip surface of the forced body sits 0.76 h inside the nominal one on average, not the half cell assumed
before (a flat forced wall in Couette flow, tests/test_particles_brinkman_wall.py), and the loads were those
of a smaller sphere: penalty F 0.758 / T 0.620 of O'Neill at 4 cells per radius (CPU) and 0.879 / 0.788 at
10 (H200, e7500bb), a first-order error.  With INSET_VISCOUS (the flat wall's no-slip surface on the nominal
one, a calibration independent of this test) the penalty loads at box 8 a, t = 2 a^2 / nu (CPU, float64):

    cells per radius   3       4       6
    penalty F          1.003   0.9995  0.996
    penalty T          1.081   1.051   1.022
    surface F          0.731   0.848   0.867
    surface T          0.642   0.775   0.808

and at box 6 a, 4 / 6 / 8 cells: penalty F 0.966 / 0.963 / 0.955, T 1.031 / 1.003 / 0.975, surface F 0.821 /
0.840 / 0.810, T 0.760 / 0.794 / 0.759 (the torque falls through O'Neill's value with N; the limit is not
pinned better than a few %).

The run stops at t = 2 a^2 / nu, in the transient: at 4 cells the loads are +1.4 % (F) / +2.3 % (T) higher at
4 a^2 / nu; at 3 cells they rise to t = 4 and fall again by t = 8 (F 1.003 / 1.015 / 0.979, T 1.081 / 1.108
/ 1.091 at t = 2 / 4 / 8: the box-scale flow, H^2 / nu = 64 a^2 / nu, still settles); box 12 a instead of 8 a:
+0.3 % (F) / +0.15 % (T) at 4 cells, box 6 a: -3.3 % / -1.9 %.  Cost: the 3D viscous step on the CPU is
~5 us per cell (single-threaded Warp), so the CPU check (3 and 4 cells per radius, box 8 a) is ``slow``
(~40 s); the issue's resolution (10 cells per radius, box 20 a) is ``gpu``.
"""
import math

import numpy as np
import pytest
import warp as wp

from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig, Layer,
                                  MaterialConfig, RegionState, SlidingWall)
from gpucav.fluid.solver import FluidSolver
from gpucav.materials import Eos
from gpucav.particles.coupling import INSET_VISCOUS, FluidCoupling
from gpucav.particles.rigid import RigidBodies, mass_properties
from gpucav.particles.surface import surface_quadrature

F_ONEILL, T_ONEILL = 1.7009, 0.944


def sphere_in_shear(cells_per_radius: int, box_radii: float = 8.0, t_end: float = 2.0, device: str = "cpu",
                    cfl: float = 0.4, inset: float = INSET_VISCOUS) -> dict[str, float]:
    """Loads on the held sphere over O'Neill's (1.7009 * 6 pi mu a^2 G, 0.944 * 4 pi mu a^3 G) at t_end a^2 / nu, for
    both measures; box_radii = the x period, the mirror-plane spacing 2 W and the height H, in radii; inset: the
    forcing's ramp inset (coupling.FluidCoupling)."""
    a, mu, rho, p0 = 1e-4, 1.0, 1000.0, 1.0e5
    c = math.sqrt(1.4 * p0 / rho)
    h = a / cells_per_radius
    n = int(round(box_radii * cells_per_radius))
    H = n * h
    G = 0.01 * c / H  # top wall at Mach 0.01
    liquid = MaterialConfig(name="liquid", eos=Eos.STIFFENED_GAS, gamma=1.4, p_inf=0.0, viscosity=mu)
    layers = tuple(Layer(axis=2, lo=k * h, hi=(k + 1) * h, state=RegionState(0, p0, rho, (G * (k + 0.5) * h, 0.0, 0.0)))
                   for k in range(n))
    sym, ns = Boundary.SYMMETRY, Boundary.NO_SLIP_WALL
    cfg = FluidConfig(geometry=Geometry.THREE_D, materials=(liquid,), viscous=True,
                      axes=(AxisConfig(-0.5 * H, 0.5 * H, n), AxisConfig(0.0, 0.5 * H, n // 2), AxisConfig(0.0, H, n)),
                      boundaries=BoundaryConfig(x_lo=Boundary.PERIODIC, x_hi=Boundary.PERIODIC, y_lo=sym, y_hi=sym,
                                                z_lo=ns, z_hi=ns, sliding_walls=(SlidingWall("z_hi", (G * H, 0.0, 0.0)),)),
                      initial=InitialConfig(background=RegionState(0, p0, rho), layers=layers))
    fs = FluidSolver(cfg, device=device)
    st, sp = fs.initial_state(), fs.new_state()
    eta = fs.max_dt(cfl)
    cp = FluidCoupling(fs, [surface_quadrature("sphere", 2 * a, "3d", 8)], ["sphere"], geometry="3d",
                       penalty_time=eta, viscosities=[mu], viscous=True, wall_axis=2, wall_position=0.0,
                       mirrors=((1, 0.0, 0), (1, 0.5 * H, 1)), inset=inset)
    rb = RigidBodies([mass_properties("sphere", 2 * a, 2500.0)], [[0.0, 0.0, a]], [[0, 0, 0]], [[1, 0, 0, 0]],
                     [[0, 0, 0]], contact=None)
    cp.update_bodies(rb)
    cp.install()
    T, t = t_end * a * a * rho / mu, 0.0
    while t < T:
        dt = min(fs.max_dt(cfl), eta)
        fs.step(st, sp, dt)
        st, sp = sp, st
        t += dt
    F0, T0 = F_ONEILL * 6 * math.pi * mu * a * a * G, T_ONEILL * 4 * math.pi * mu * a ** 3 * G
    F, M = cp.forces(rb)
    Fp, Mp = cp.penalty_loads(rb)
    return {"surface_F": F[0, 0] / F0, "surface_T": M[0, 1] / T0, "penalty_F": Fp[0, 0] / F0,
            "penalty_T": Mp[0, 1] / T0, "side_force": abs(Fp[0, 1]) / F0, "h_over_a": h / a,
            "mach": G * H / c, "reynolds": G * a * a * rho / mu}


@pytest.mark.slow
def test_sphere_on_wall_in_shear_flow_cpu():
    """3 and 4 cells per radius, box 8 a (measured at 2 a^2 / nu, 4 cells: penalty F 0.9995, T 1.051; surface F
    0.848, T 0.775 of O'Neill; 3 cells: penalty T 1.081, surface F 0.731, T 0.642).

    Penalty measure: within the issue's 10 % of O'Neill at 4 cells.  Surface measure: within 30 % (the probe
    extrapolation alone reads 16-27 % low at 4 cells, plus the few % the loads still move by at 2 a^2 / nu).
    Both converge: the torque and the surface loads are closer to O'Neill at 4 cells than at 3 (the penalty
    force is within 0.5 % at both, below what the box and the end time decide)."""
    coarse, fine = sphere_in_shear(3), sphere_in_shear(4)
    assert fine["mach"] <= 0.0101 and fine["reynolds"] < 0.01
    assert abs(fine["penalty_F"] - 1.0) < 0.10 and abs(fine["penalty_T"] - 1.0) < 0.10
    assert abs(fine["surface_F"] - 1.0) < 0.30 and abs(fine["surface_T"] - 1.0) < 0.30
    for key in ("penalty_T", "surface_F", "surface_T"):
        assert abs(fine[key] - 1.0) < 0.85 * abs(coarse[key] - 1.0), key
    assert fine["side_force"] < 1e-9  # the mirror planes: no load across the flow


@pytest.mark.gpu
def test_sphere_on_wall_in_shear_flow_gpu():
    """The issue's resolution: 10 cells per radius, box 20 a (x period, H, mirror spacing).  Penalty measure within
    the issue's 10 % of O'Neill (CPU at box 8 a: +5 % torque at 4 cells, +2 % at 6, converging); surface measure
    within 20 % (the probe extrapolation alone: -4 to -8 % at 10 cells; but on the CPU at box 6 a the surface
    loads went 0.84 / 0.79 -> 0.81 / 0.76 from 6 to 8 cells, so this part may fail).  On an H200 at 6091624 (2026-12-25, with INSET_VISCOUS): penalty F 0.985, T 0.980,
    surface F 0.890, T 0.829 (docs/bench/h200_oneill10_6091624_2026-12-25.log); with the inset 1/2 of before
    (H200 e7500bb): penalty F 0.879, T 0.788."""
    if not wp.is_cuda_available():
        pytest.skip("needs CUDA")
    r = sphere_in_shear(10, box_radii=20.0, device="cuda:0")
    assert abs(r["penalty_F"] - 1.0) < 0.10 and abs(r["penalty_T"] - 1.0) < 0.10, r  # the check
    assert abs(r["surface_F"] - 1.0) < 0.20 and abs(r["surface_T"] - 1.0) < 0.20, r
