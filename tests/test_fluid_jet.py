"""Nozzle inflow, wall-shear map and the Homann stagnation-point verification (kernels/fluid/jet.py)."""
import numpy as np

from gpucav.config import DrivingPressure
from gpucav.fluid.initial import conserved_from_primitives, primitive_fields
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FarFieldPressure, FluidConfig, Geometry,
                                  InitialConfig, MaterialConfig, NozzleConfig, ProbeConfig, Profile, RegionState)
from gpucav.fluid.probes import WallShearMaps
from gpucav.fluid.solver import FluidSolver, advance
from gpucav.materials import Eos
from gpucav.verification.homann import FPP0, homann_fields, homann_pressure

GAMMA = 1.4


def _state(s, cfg, ur, uz, p, rho0, p0):
    f = primitive_fields(cfg, s.grid, s.mats)
    f["u"][0][0], f["u"][1][0], f["p"][0] = ur, uz, p
    f["rho"][0][0] = rho0 * (p / p0) ** (1.0 / GAMMA)
    return s.state_from_interior(conserved_from_primitives(f["alpha"], f["rho"], f["u"], f["p"], s.mats))


def test_homann_wall_shear():
    """Homann's axisymmetric stagnation-point flow in r-z, 5 cells per sqrt(nu/a), edge Mach 0.1: the wall
    shear map within 3 % of f''(0) mu a r sqrt(a/nu) (f''(0) = 1.31194) over 0.5 <= r sqrt(a/nu) <= 6.

    Set-up: r in [0, 8], z in [0, 4] (units of sqrt(nu/a)); top: nozzle kind with the Homann outer flow
    u_r = a r, u_z = -2 a (H - delta*) (delta* = 0.5689 sqrt(nu/a)); side: far field at Homann's exact
    pressure p0 - rho a^2 r^2/2 - 2 rho a nu (f^2 + f') with the radiation memory started at the
    initial state; wall: no slip with the second-order ghost; low-Mach correction on; ideal gas.  Started
    from the exact solution and run 1.5/a (the viscous time of the layer is 1/a: a wrong viscous term moves
    the wall shear within it -- the missing u_r/r in div u on r-faces had put it 37 % low at the axis), the
    wall shear averaged over the last 0.5/a.  Measured: within 0.3 % for r <= 6 (the outflow boundary pulls
    it 1.7 % low in its last 2 cells, excluded).  3 %: the issue's bound, ~10x the measured error, which
    is the O(dx^2) discretisation and O(M^2) compressibility."""
    a, nu, rho0 = 1.0, 1.0, 1.0
    R, H, res = 8.0, 4.0, 5
    c0 = max(a * R, 2 * a * H) / 0.1
    p0 = rho0 * c0 * c0 / GAMMA
    dstar = 0.5689
    gas = MaterialConfig(name="gas", eos=Eos.IDEAL_GAS, gamma=GAMMA, viscosity=nu * rho0)
    st = RegionState(0, p0, rho0)
    cfg = FluidConfig(
        geometry=Geometry.AXISYMMETRIC, axes=(AxisConfig(0, R, int(R * res)), AxisConfig(0, H, int(H * res))),
        materials=(gas,), viscous=True, low_mach=True,
        boundaries=BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.NO_SLIP_WALL,
                                  y_hi=Boundary.NOZZLE, no_slip_second_order=True, inflow_state=st,
                                  inflow_speed=2 * a * (H - dstar), nozzle=NozzleConfig(strain=a),
                                  far_field_pressure=FarFieldPressure.HOMANN, far_field_origin=(0.0, 0.0)),
        initial=InitialConfig(background=st), probes=ProbeConfig(wall_shear=True))
    assert cfg.problems() == []
    s = FluidSolver(cfg, driving=DrivingPressure(p0=p0))
    g = s.grid
    r, z = np.meshgrid(g.centers(0), g.centers(1), indexing="xy")
    ur, uz = homann_fields(r, z, a, nu)
    state = _state(s, cfg, ur, uz, homann_pressure(r, z, a, nu, rho0, p0), rho0, p0)
    # radiation memory V = p' - z u_R of the initial (steady) outflow, so that the start sends in no wave
    pr = s.primitives_numpy()
    zc, rf = g.centers(1), g.faces[0][-1]
    rho, p = pr["rho_mix"][0, :, -1], pr["p"][0, :, -1]
    u_R = (pr["u"][0][0, :, -1] * rf + pr["u"][1][0, :, -1] * zc) / np.hypot(rf, zc)
    target = p0 + s.boundaries.p_offset["x_hi"].numpy()[0]
    s.boundaries.ff_memory["x_hi"].assign((p - target - rho * np.sqrt(GAMMA * p / rho) * u_R)[None, :])
    shear = WallShearMaps(s, "y_lo")
    taus = []
    for k in range(15):
        state = advance(s, state, 0.1 * (k + 1), 0.4)
        if k >= 10:
            shear.accumulate(0.0)
            taus.append(shear.maps()["tau_0"])
    rc = g.centers(0)
    exact = FPP0 * nu * rho0 * a * rc * np.sqrt(a / nu)
    sel = (rc >= 0.5) & (rc <= 6.0)
    err = np.mean(taus, axis=0)[sel] / exact[sel] - 1.0
    assert np.max(np.abs(err)) < 0.03, err


def test_wall_shear_map_is_exact_for_a_quadratic_profile():
    """u_x = b1 y + b2 y^2 over a no-slip wall at y = 0 (planar 2D, uniform cells): the map's second-order
    one-sided gradient is exact for it, tau_w = mu b1 (to round-off, 1e-12 relative)."""
    mu, b1, b2 = 2.5e-3, 3.0e4, -7.0e6
    gas = MaterialConfig(name="gas", eos=Eos.IDEAL_GAS, gamma=GAMMA, viscosity=mu)
    st = RegionState(0, 1e5, 1.2)
    cfg = FluidConfig(geometry=Geometry.PLANAR_2D, axes=(AxisConfig(0, 1e-3, 8), AxisConfig(0, 1e-3, 10)),
                      materials=(gas,), boundaries=BoundaryConfig(y_lo=Boundary.NO_SLIP_WALL),
                      initial=InitialConfig(background=st), probes=ProbeConfig(wall_shear=True))
    s = FluidSolver(cfg)
    y = s.grid.centers(1)[:, None] * np.ones((1, 8))
    state = _state(s, cfg, b1 * y + b2 * y * y, 0.0 * y, np.full(y.shape, 1e5), 1.2, 1e5)
    assert state is not None
    sh = WallShearMaps(s, "y_lo")
    sh.accumulate(1e-6)
    tau = sh.maps()
    assert np.allclose(tau["tau_0"], mu * b1, rtol=1e-12, atol=0)
    assert np.allclose(tau["rms"], mu * b1, rtol=1e-12, atol=0) and np.allclose(tau["peak"], mu * b1, rtol=1e-12)


def test_nozzle_face_velocity_is_the_tanh_profile():
    """Nozzle ghosts: the face value (ghost + inner) / 2 of u_n is Michalke's U (1 + tanh(R / (4 theta) (R / s -
    s / R))) / 2 to round-off (the orifice centred off the origin, 3D), the tangential face velocity 0 (no-slip
    plate), and the profile's momentum thickness int u/U (1 - u/U) ds is theta within 4 % (R / theta = 8:
    the profile's curvature; -> theta for R >> theta; the trapezoid sum on 4 cells per theta)."""
    U, Rn, th = 50.0, 0.4e-3, 0.05e-3
    cen = (0.1e-3, -0.2e-3)
    water = MaterialConfig(name="water")
    cfg = FluidConfig(geometry=Geometry.THREE_D,
                      axes=(AxisConfig(-1e-3, 1e-3, 80), AxisConfig(-1e-3, 1e-3, 80), AxisConfig(0, 1e-4, 2)),
                      materials=(water,),
                      boundaries=BoundaryConfig(z_lo=Boundary.NOZZLE, inflow_speed=U, inflow_radius=Rn,
                                                inflow_profile=Profile.TANH, nozzle=NozzleConfig(center=cen, theta=th)),
                      initial=InitialConfig(background=RegionState(0, 1e5, velocity=(1.0, 2.0, 3.0))))
    assert cfg.problems() == []
    s = FluidSolver(cfg)
    s.initial_state()
    w = s.w.numpy()
    h = s.grid.halo
    n = s.nmat
    face = 0.5 * (w[:, h - 1] + w[:, h])[:, h:-h, h:-h]  # (var, y, x)
    x, y = s.grid.centers(0), s.grid.centers(1)
    X, Y = np.meshgrid(x, y, indexing="xy")
    sd = np.hypot(X - cen[0], Y - cen[1])
    prof = 0.5 * (1.0 + np.tanh(Rn / (4 * th) * (Rn / np.maximum(sd, 1e-3 * Rn) - sd / Rn)))
    assert np.allclose(face[2 * n + 2], U * prof, rtol=0, atol=1e-12 * U)
    assert np.allclose(face[2 * n], 0.0, atol=1e-12) and np.allclose(face[2 * n + 1], 0.0, atol=1e-12)
    row = np.argmin(np.abs(y - cen[1]))
    u = face[2 * n + 2][row] / U
    theta = np.trapezoid(u * (1 - u), x) / 2.0  # both sides of the centre
    assert abs(theta / th - 1.0) < 0.04, theta / th
