"""Summary analyses of the nuclei module on plain arrays (no Case): low-frequency sound speed of a bubbly
liquid, pulse arrival times, per-shell statistics of a bubble cloud."""
from __future__ import annotations

import math

import numpy as np


def bubble_stiffness(k: float, pg0, sigma: float, R0):
    """Quasi-static bulk modulus of one nucleus, K_b = -V dp_B/dV at R0 [Pa].

    p_B = p_g0 (R0/R)^(3k) + p_v - 2 sigma / R gives dp_B/dR = -3 k p_g0 / R0 + 2 sigma / R0^2 at R0, and
    dV/V = 3 dR/R, so K_b = k p_g0 - 2 sigma / (3 R0); p_g0 = p_eq + 2 sigma / R0 - p_v (the model's own gas
    pressure).  In the low-frequency limit the liquid pressure equals p_B (no inertia, no damping)."""
    return k * np.asarray(pg0) - 2.0 * sigma / (3.0 * np.asarray(R0))


def low_frequency_speed(alpha: float, rho_l: float, c_l: float, K_gas: float) -> float:
    """omega -> 0 limit of the linear theory (Commander & Prosperetti 1989; Wood 1930 with K_gas = k p):
    1 / (rho_m c^2) = (1 - alpha) / (rho_l c_l^2) + alpha / K_gas, rho_m = (1 - alpha) rho_l (gas mass
    neglected) [m/s]."""
    comp = (1.0 - alpha) / (rho_l * c_l * c_l) + alpha / K_gas
    return 1.0 / math.sqrt((1.0 - alpha) * rho_l * comp)


def bubbly_wavenumber(omega, alpha: float, R0: float, pg0: float, *, rho_l: float, c_l: float, rho_b: float,
                      c_b: float, mu: float, sigma: float, k: float, exact: bool = False, radiation=1.0):
    """Complex wavenumber k(omega) of a weak plane wave e^{i(omega t - k x)} in a liquid with monodisperse
    bubbles (Im k < 0: attenuation) [1/m]: Commander & Prosperetti (1989),

        k^2 = omega^2 / c_l^2 + 4 pi n R0 omega^2 (rho_l / rho_b) / (omega_0^2 - omega^2 + 2 i b omega),

    with the damping mechanisms the nuclei model has: viscous 2 mu / (rho_b R0^2) and acoustic radiation
    omega^2 R0 / (2 c_b) in b, no thermal damping (polytropic gas, fixed k); omega_0^2 = (3 k p_g0 - 2 sigma / R0)
    / (rho_b R0^2), n = alpha / (4/3 pi R0^3).  rho_l, c_l: the fluid the wave runs in; rho_b, c_b: the liquid of
    the bubble equation (eq. 15).  ``radiation`` (scalar or one per omega) scales the acoustic-radiation part of b:
    1 is Commander & Prosperetti's; a two-way nucleus keeps self_correction_radiation(...) of it net.
    ``exact``: instead of b, the exact linearisation of the model's Keller-Miksis
    equation, x = -p (1 + i omega R0 / c_b) / (rho_b R0 D), D = omega_0^2 - omega^2 + i omega (4 mu / (rho_b R0^2)
    + omega_0^2 R0 / c_b) - 4 mu omega^2 / (rho_b R0 c_b) (the same to first order in R0 omega / c_b)."""
    w = np.asarray(omega, dtype=float)
    n = alpha / (4.0 / 3.0 * math.pi * R0**3)
    w0sq = (3.0 * k * pg0 - 2.0 * sigma / R0) / (rho_b * R0 * R0)
    if exact:
        if np.any(np.asarray(radiation) != 1.0):
            raise ValueError("bubbly_wavenumber: 'radiation' applies to the Commander-Prosperetti form (exact=False)")
        den = (w0sq - w * w + 1j * w * (4.0 * mu / (rho_b * R0 * R0) + w0sq * R0 / c_b)
               - 4.0 * mu * w * w / (rho_b * R0 * c_b)) / (1.0 + 1j * w * R0 / c_b)
    else:
        b = 2.0 * mu / (rho_b * R0 * R0) + np.asarray(radiation, dtype=float) * w * w * R0 / (2.0 * c_b)
        den = w0sq - w * w + 2j * b * w
    return np.sqrt(w * w / (c_l * c_l) + 4.0 * math.pi * n * R0 * w * w * (rho_l / rho_b) / den)


def self_correction_radiation(omega, sigma, c: float, lag: float, on: bool = True):
    """Fraction of eq. 15's acoustic-radiation damping that a two-way nucleus keeps net in a bubbly liquid whose
    void the kernels smooth into a continuum (sigma >~ the bubble spacing), with the lagged self-correction of
    kernels/nuclei/dynamics.py correct_pressure (a one-pole filter H = 1 / (1 + i omega tau), tau = lag sigma / c,
    on the incompressible self-field inc = rho V'' / (4 pi sigma sqrt(pi))) [-].

    A bubble's own field on the grid is inc plus its radiation reaction -rho (d^3 V / dt^3) / (4 pi c) (the
    retarded self-field of any compact source, whatever its shape).  In a continuum of nuclei (a lattice, or a
    void field smooth on the grid) the other bubbles' fields cancel that radiation reaction in the coherent wave
    the grid carries (an ordered array scatters nothing out of it): the sampled pressure holds the mean field and
    a real near-field part, no net radiation reaction, and eq. 15's own R/c terms are the only radiation damping.
    So without the correction a nucleus keeps all of it (fraction 1, as Commander & Prosperetti assume), and the
    correction removes, besides Re(H) inc, the quadrature part Im(H) inc = (lag / sqrt(pi)) / (1 + (omega tau)^2)
    times the radiation reaction: the fraction kept is 1 - (lag / sqrt(pi)) / (1 + (omega lag sigma / c)^2).
    lag = 0 (inc removed at once) or no correction: 1; lag = sqrt(pi) (the one pole matching the grid's build-up
    to first order in omega sigma / c): ~0 for omega sigma / c << 1, the ordered array's exact result, but ~0.5
    at omega sigma / c ~ 1, where one pole no longer follows the grid."""
    w = np.asarray(omega, dtype=float)
    if not on or lag <= 0.0:
        return np.ones_like(w)
    wt = w * lag * np.asarray(sigma, dtype=float) / c
    return 1.0 - (lag / math.sqrt(math.pi)) / (1.0 + wt * wt)


def natural_frequency(R0: float, pg0: float, rho_b: float, sigma: float, k: float) -> float:
    """Undamped natural frequency f0 = omega_0 / (2 pi) of one nucleus (polytropic gas, surface tension) [Hz]."""
    return math.sqrt((3.0 * k * pg0 - 2.0 * sigma / R0) / (rho_b * R0 * R0)) / (2.0 * math.pi)


def peak_time(t: np.ndarray, p: np.ndarray) -> float:
    """Time of the maximum of a sampled signal, refined by the parabola through the largest sample and its
    neighbours [s] (NaN if the maximum sits at an end)."""
    t, p = np.asarray(t, float), np.asarray(p, float)
    ok = np.isfinite(p)
    t, p = t[ok], p[ok]
    i = int(np.argmax(p))
    if i == 0 or i == len(p) - 1:
        return math.nan
    t0, t1, t2 = t[i - 1: i + 2]
    p0, p1, p2 = p[i - 1: i + 2]
    # vertex of the parabola through three (possibly unevenly spaced) points
    num = (t1 - t0) ** 2 * (p1 - p2) - (t1 - t2) ** 2 * (p1 - p0)
    den = (t1 - t0) * (p1 - p2) - (t1 - t2) * (p1 - p0)
    return float(t1 - 0.5 * num / den) if den != 0 else float(t1)


def pulse_centroid(t: np.ndarray, p: np.ndarray, base: float, floor: float = 0.02) -> float:
    """Time centroid int t (p - base) dt / int (p - base) dt of the pulse around the sampled maximum [s],
    over the contiguous samples where p - base >= floor * (max - base) (trapezoids).

    For a linear medium the centroid delay between two stations is d(arg P)/d omega at omega = 0: the
    omega -> 0 group delay, which equals the distance over the low-frequency limit of the phase speed; dispersion
    and attenuation (both O(omega^2) there) do not move it.  The floor cuts the record off where it only holds
    round-off and late reflections."""
    t, q = np.asarray(t, float), np.asarray(p, float) - base
    ok = np.isfinite(q)
    t, q = t[ok], q[ok]
    i = int(np.argmax(q))
    lim = floor * q[i]
    a = i
    while a > 0 and q[a - 1] >= lim:
        a -= 1
    b = i
    while b < len(q) - 1 and q[b + 1] >= lim:
        b += 1
    if a == 0 or b == len(q) - 1:
        return math.nan  # the pulse is not complete in the record
    tt, qq = t[a: b + 1], q[a: b + 1]
    return float(np.trapezoid(tt * qq, tt) / np.trapezoid(qq, tt))


__all__ = ["bubble_stiffness", "bubbly_wavenumber", "low_frequency_speed", "natural_frequency", "peak_time", "pulse_centroid",
           "self_correction_radiation"]
