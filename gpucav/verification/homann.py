"""Homann's (1936) axisymmetric stagnation-point flow against a wall at z = 0 (exact Navier-Stokes solution).

Outer flow u_r = a r, u_z = -2 a z; viscous solution with eta = z sqrt(a / nu):

    u_r = a r f'(eta),   u_z = -2 sqrt(a nu) f(eta),   f''' + 2 f f'' - f'^2 + 1 = 0,
    f(0) = f'(0) = 0,  f'(inf) = 1,   f''(0) = 1.311938 (White, Viscous Fluid Flow, 3rd ed., sec. 3-8.2),
    p = p0 - rho a^2 r^2 / 2 - 2 rho a nu (f^2 + f'),
    wall shear tau_w = mu du_r/dz = f''(0) mu a r sqrt(a / nu),  displacement thickness 0.5689 sqrt(nu / a).
"""
from __future__ import annotations

import functools

import numpy as np
from scipy.integrate import solve_bvp

__all__ = ["homann_profile", "homann_fields", "homann_pressure", "FPP0"]

FPP0 = 1.311938  # f''(0), White (2006) Table 3-1 / sec. 3-8.2


@functools.lru_cache(maxsize=4)
def homann_profile(eta_max: float = 10.0, points: int = 401):
    """(eta, f, f', f'') on [0, eta_max] from a collocation solve of the Homann ODE (tol 1e-8)."""
    eta = np.linspace(0.0, eta_max, points)

    def rhs(x, y):
        return np.vstack([y[1], y[2], y[1] ** 2 - 2.0 * y[0] * y[2] - 1.0])

    def bc(ya, yb):
        return np.array([ya[0], ya[1], yb[1] - 1.0])

    guess = np.vstack([eta - 1.0 + np.exp(-eta), 1.0 - np.exp(-eta), np.exp(-eta)])
    sol = solve_bvp(rhs, bc, eta, guess, tol=1e-8, max_nodes=100000)
    if not sol.success:
        raise RuntimeError(f"Homann profile: {sol.message}")
    y = sol.sol(eta)
    return eta, y[0], y[1], y[2]


def _interp(eta_q, k: int):
    eta, *ys = homann_profile()
    e = np.asarray(eta_q, float)
    out = np.interp(e, eta, ys[k])
    if k == 0:  # f ~ eta - 0.5689 beyond the table
        out = np.where(e > eta[-1], ys[0][-1] + (e - eta[-1]), out)
    elif k == 1:
        out = np.where(e > eta[-1], 1.0, out)
    return out


def homann_fields(r, z, a: float, nu: float):
    """(u_r, u_z) of the exact solution at points (r, z) [m/s] (z = distance from the wall)."""
    eta = np.asarray(z, float) * np.sqrt(a / nu)
    return a * np.asarray(r, float) * _interp(eta, 1), -2.0 * np.sqrt(a * nu) * _interp(eta, 0)


def homann_pressure(r, z, a: float, nu: float, rho: float, p0: float = 0.0):
    """p0 - rho a^2 r^2 / 2 - 2 rho a nu (f^2 + f') [Pa] at (r, z)."""
    eta = np.asarray(z, float) * np.sqrt(a / nu)
    f, fp = _interp(eta, 0), _interp(eta, 1)
    return p0 - 0.5 * rho * a * a * np.asarray(r, float) ** 2 - 2.0 * rho * a * nu * (f * f + fp)
