"""A reference for bubble clouds on plain arrays (no Case, no grid): interacting spherical bubbles.

Every bubble i obeys the Keller-Miksis form of eq. 15 in the liquid (sound speed c) driven by the far field
p_inf(t) plus the incompressible pressure that every other bubble j (and the mirror images of all bubbles in
walls and symmetry planes) radiates to its centre,

    p_enc,i = p_inf(t) + rho sum_j M_ij (R_j^2 R_j'' + 2 R_j R_j'^2),   M_ij = sum_images 1 / |x_i - S x_j|,

the classic discrete model of a cloud (point bubbles, potential flow between them; e.g. Fuster & Colonius
2011 use it as their reference).  The interaction is linear in the accelerations, so each right-hand side
solves one N x N system for R''.  The time derivative of the interaction pressure is left out of the
Keller-Miksis term R/(rho c) dp_enc/dt (it would need R'''; an O(R / (c t_collapse)) correction), and the
bubbles do not move.  It is what an Euler-Lagrange model on a grid should approach once the grid resolves the
spacing; the grid adds the liquid's compressibility between the bubbles (travel times) and smooths the near
field over the kernel width.

retarded_cloud is the same model with each neighbour's pressure arriving a travel time d/c late (the
compressible far field between the bubbles; explicit, RK4 at a fixed step).

Cost: one dense solve per right-hand side, so N up to ~10^3 bubbles (the octant of a 250-bubble cloud: 31
bubbles and 7 images, ~10 s for 6 us on one CPU core).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp


@dataclass(frozen=True)
class Liquid:
    rho: float  # [kg/m^3]
    c: float  # [m/s]
    mu: float  # [Pa s]
    sigma: float  # [N/m]
    pv: float  # vapour pressure in the bubbles [Pa]
    k: float  # polytropic exponent of the gas [-]


def image_operators(mirrors: list[tuple[int, float]]) -> list[tuple[np.ndarray, np.ndarray]]:
    """The reflections x -> s * x + o of every combination of at most one mirror plane per axis (identity
    first).  ``mirrors``: (axis, plane coordinate) of each wall or symmetry plane."""
    per_axis: list[list[tuple[int, float] | None]] = [[None] for _ in range(3)]
    for a, f in mirrors:
        per_axis[a].append((a, f))
    ops = []
    for combo in itertools.product(*per_axis):
        s, o = np.ones(3), np.zeros(3)
        for m in combo:
            if m is not None:
                s[m[0]], o[m[0]] = -1.0, 2.0 * m[1]
        ops.append((s, o))
    return ops


def influence_matrix(pos: np.ndarray, mirrors: list[tuple[int, float]]) -> np.ndarray:
    """M_ij = sum over the images S of bubble j of 1 / |x_i - S x_j|, without the zero-distance term (a bubble
    on a plane is its own image) [1/m]."""
    pos = np.asarray(pos, float)
    M = np.zeros((len(pos), len(pos)))
    for s, o in image_operators(mirrors):
        d = np.linalg.norm(pos[:, None, :] - (pos * s + o)[None, :, :], axis=2)
        with np.errstate(divide="ignore"):
            inv = np.where(d > 1e-12 * max(float(np.abs(pos).max()), 1e-300), 1.0 / d, 0.0)
        M += inv
    return M


def spherical_wave_drive(p_ref: Callable[[float], float], dp_ref: Callable[[float], float], r, c: float,
                         t_end: float, step: float = 1e-9) -> tuple[Callable, Callable]:
    """Per-bubble far field (p, dp/dt) [Pa, Pa/s], as callables of t returning arrays (n,), of the spherically
    symmetric incident wave whose value at the centre is p_ref(t): at distance r_i (linear acoustics, sound
    speed c, the field regular at the centre)

        p_i(t) = c / (2 r_i) int_{t - r_i/c}^{t + r_i/c} p_ref(s) ds,   p_i'(t) = c / (2 r_i) (p_ref(t + r_i/c) - p_ref(t - r_i/c)).

    The integral is the cumulative trapezoid of p_ref on ``step`` over [-max r/c, t_end + max r/c] (for the sin^2
    dip of cases/bubble_cloud_collapse.py at 1 ns: < 1 Pa); a bubble within 5 steps' travel of the centre
    (r_i < 5 c step) takes p_ref itself (the window changes the dip by < (r/c)^2 p''/6, < 0.1 Pa there)."""
    r = np.asarray(r, float).reshape(-1)
    w = r / c
    wmax = float(w.max()) if len(w) else 0.0
    tf = np.arange(-wmax - 2 * step, t_end + wmax + 2 * step, step)
    pf = np.array([float(p_ref(x)) for x in tf])
    P = np.concatenate([[0.0], np.cumsum(0.5 * (pf[1:] + pf[:-1]) * step)])
    near = w < 5 * step
    ws = np.where(near, 1.0, w)

    def p(t):
        out = (np.interp(t + ws, tf, P) - np.interp(t - ws, tf, P)) / (2 * ws)
        return np.where(near, float(p_ref(t)), out)

    def dp(t):
        out = (np.interp(t + ws, tf, pf) - np.interp(t - ws, tf, pf)) / (2 * ws)
        return np.where(near, float(dp_ref(t)), out)

    return p, dp


def interacting_cloud(pos, R0, pg0, liquid: Liquid, p_inf: Callable[[float], float],
                      dp_inf: Callable[[float], float], t_end: float, *, mirrors=(), rtol: float = 1e-8,
                      max_step: float = 5e-9) -> dict[str, np.ndarray]:
    """Integrate the interacting bubbles from rest at R0 (gas pressure pg0 there) over [0, t_end].

    ``p_inf`` / ``dp_inf``: the far-field pressure [Pa] and its rate [Pa/s] at t, one value for all bubbles or an
    array (n,) of one per bubble (e.g. spherical_wave_drive's).

    Returns per bubble: ``t_max``/``R_max`` the largest maximum of R, ``t_min``/``R_min`` the first minimum
    after it (NaN if none: the same rule as the nuclei kernels' ext record), ``p_peak`` the gas pressure there
    pg0 (R0 / R_min)^(3k); and the history ``t`` (m,), ``R`` (N, m)."""
    pos = np.asarray(pos, float).reshape(-1, 3)
    R0 = np.asarray(R0, float)
    pg0 = np.asarray(pg0, float)
    n = len(R0)
    M = influence_matrix(pos, list(mirrors))
    L = liquid
    rho, c, mu, k = L.rho, L.c, L.mu, L.k

    def rhs(t, y):
        R, U = y[:n], y[n:]
        pg = pg0 * (R0 / R) ** (3.0 * k)
        pB = pg + L.pv - 2.0 * L.sigma / R - 4.0 * mu * U / R
        dpB = -3.0 * k * pg * U / R + 2.0 * L.sigma * U / R**2 + 4.0 * mu * U**2 / R**2
        f = 1.0 + U / c
        A = (f[:, None] * M) * (R**2)[None, :]
        A[np.diag_indices(n)] += (1.0 - U / c) * R + 4.0 * mu / (rho * c)
        b = (f * (pB - p_inf(t) - rho * (M @ (2.0 * R * U**2))) / rho - 1.5 * (1.0 - U / (3.0 * c)) * U**2
             + R / (rho * c) * (dpB - dp_inf(t)))
        return np.concatenate([U, np.linalg.solve(A, b)])

    atol = np.concatenate([np.full(n, 1e-13), np.full(n, 1e-6)])
    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([R0, np.zeros(n)]), method="RK45", rtol=rtol, atol=atol,
                    max_step=max_step)
    return _record(sol.t, sol.y[:n], sol.y[n:], R0, pg0, k)


def _record(t, R, U, R0, pg0, k) -> dict[str, np.ndarray]:
    """Per bubble the largest maximum of R and the first minimum after it (R' = 0 by linear interpolation of R'
    between the stored times), the gas pressure there, and the history."""
    n = len(R0)
    out = {k_: np.full(n, math.nan) for k_ in ("t_max", "R_max", "t_min", "R_min", "p_peak")}
    for i in range(n):
        u0, u1 = U[i, :-1], U[i, 1:]
        th = np.diff(t) * u0 / np.where(u0 != u1, u0 - u1, 1.0)
        Rx = R[i, :-1] + 0.5 * u0 * th
        tx = t[:-1] + th
        maxima = np.flatnonzero((u0 > 0) & (u1 <= 0))
        if len(maxima) == 0:
            continue
        j = maxima[np.argmax(Rx[maxima])]
        out["t_max"][i], out["R_max"][i] = tx[j], Rx[j]
        minima = np.flatnonzero((u0 < 0) & (u1 >= 0) & (np.arange(len(u0)) > j))
        if len(minima):
            m = minima[0]
            out["t_min"][i], out["R_min"][i] = tx[m], Rx[m]
            out["p_peak"][i] = pg0[i] * (R0[i] / Rx[m]) ** (3.0 * k)
    out["t"], out["R"] = t, R
    return out


def retarded_cloud(pos, R0, pg0, liquid: Liquid, p_inf: Callable[[float], float],
                   dp_inf: Callable[[float], float], t_end: float, *, mirrors=(), step: float | None = None,
                   ) -> dict[str, np.ndarray]:
    """The interacting bubbles of interacting_cloud with the interaction retarded by the travel time: bubble j's
    (and its images') pressure reaches bubble i a time d_ij / c later,

        p_enc,i(t) = p_inf,i(t) + rho sum_j,images (R_j^2 R_j'' + 2 R_j R_j'^2)(t - d_ij / c) / d_ij,

    the linear-acoustics (compressible far field) form of the same point-bubble model: what a compressible grid
    carries between resolved-apart nuclei, where the incompressible model lets it arrive at once.  Since every
    neighbour term comes from the past, each bubble's Keller-Miksis equation is explicit in its own R''; RK4 at a
    fixed ``step`` with the history of q_j = R_j^2 R_j'' + 2 R_j R_j'^2 at the steps, interpolated linearly at
    t - d/c (for the octant of bubble_cloud_collapse R_max and the collapse time agree to 1e-3 um / 1e-3 us
    between 0.5 and 0.25 ns; None: 0.5 ns or the shortest travel time if shorter).  ``step`` must not exceed
    the shortest travel time (the stages would read the
    future; an explicit instantaneous coupling is unstable for a dense cloud: the neighbours' added mass exceeds
    the bubble's own).  A non-finite or non-positive radius ends the history there.  Returns what
    interacting_cloud returns."""
    pos = np.asarray(pos, float).reshape(-1, 3)
    R0 = np.asarray(R0, float)
    pg0 = np.asarray(pg0, float)
    n = len(R0)
    L = liquid
    rho, c, mu, k = L.rho, L.c, L.mu, L.k
    ii, jj, dd = [], [], []
    scale = 1e-12 * max(float(np.abs(pos).max()), 1e-300)
    for s, o in image_operators(list(mirrors)):
        d = np.linalg.norm(pos[:, None, :] - (pos * s + o)[None, :, :], axis=2)
        i_, j_ = np.nonzero(d > scale)
        ii.append(i_), jj.append(j_), dd.append(d[i_, j_])
    ii, jj, dd = np.concatenate(ii), np.concatenate(jj), np.concatenate(dd)
    lag = dd / c
    if step is None:
        step = min(0.5e-9, float(lag.min())) if len(lag) else 0.5e-9
    if len(lag) and lag.min() < step:
        raise ValueError(f"step: {step} s exceeds the shortest travel time {lag.min():.3g} s between bubbles")
    m = int(math.ceil(t_end / step))
    Q = np.zeros((m + 2, n))

    def interaction(t):
        x = np.maximum((t - lag) / step, 0.0)
        i0 = np.floor(x).astype(int)
        fr = x - i0
        q = Q[i0, jj] * (1.0 - fr) + Q[np.minimum(i0 + 1, m + 1), jj] * fr
        return rho * np.bincount(ii, weights=q / dd, minlength=n)

    def accel(t, R, U):
        pg = pg0 * (R0 / R) ** (3.0 * k)
        pB = pg + L.pv - 2.0 * L.sigma / R - 4.0 * mu * U / R
        dpB = -3.0 * k * pg * U / R + 2.0 * L.sigma * U / R**2 + 4.0 * mu * U**2 / R**2
        b = ((1.0 + U / c) * (pB - p_inf(t) - interaction(t)) / rho - 1.5 * (1.0 - U / (3.0 * c)) * U**2
             + R / (rho * c) * (dpB - dp_inf(t)))
        return b / ((1.0 - U / c) * R + 4.0 * mu / (rho * c))

    R, U = R0.copy(), np.zeros(n)
    Rh, Uh = [R.copy()], [U.copy()]
    h, t = step, 0.0
    for s_ in range(m):
        a1 = accel(t, R, U)
        Q[s_] = R**2 * a1 + 2.0 * R * U**2
        a2 = accel(t + 0.5 * h, R + 0.5 * h * U, U + 0.5 * h * a1)
        a3 = accel(t + 0.5 * h, R + 0.5 * h * (U + 0.5 * h * a1), U + 0.5 * h * a2)
        a4 = accel(t + h, R + h * (U + 0.5 * h * a2), U + h * a3)
        R = R + h / 6.0 * (U + 2.0 * (U + 0.5 * h * a1) + 2.0 * (U + 0.5 * h * a2) + (U + h * a3))
        U = U + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        t += h
        if not (np.all(np.isfinite(R)) and np.all(R > 0) and np.all(np.isfinite(U))):
            break
        Rh.append(R.copy())
        Uh.append(U.copy())
    T = np.arange(len(Rh)) * h
    return _record(T, np.array(Rh).T, np.array(Uh).T, R0, pg0, k)


__all__ = ["Liquid", "image_operators", "influence_matrix", "interacting_cloud", "retarded_cloud", "spherical_wave_drive"]
