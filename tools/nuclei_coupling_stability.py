#!/usr/bin/env python3
"""Linear stability of the nuclei's lagged two-way coupling (why nuclei.step_limit 'grid' drops the gas stiffness).

Model: the in-phase mode of a uniform cloud, no radiation, no damping (the worst case for the coupling).  Per
flow step h (scaled to 1): the fluid updates the liquid pressure with the bubbles' volume rate deposited at the
step start, held (r-z) or extrapolated with its slope (3D, NucleiSolver.source), q_{n+1} = q_n + B^2 (r_n +
e a_n / 2); then each bubble integrates v'' = -A^2 v - q(s) exactly (the per-bubble adaptive sub-steps) with q
linear over the step between the two samples.  A = omega_b h (the bubble's own gas stiffness k p_g / (rho R^2)),
B = omega_g h (the liquid feedback, 3 alpha c^2 / R^2 for a uniform monodisperse cloud).  The table is the
spectral radius of the one-step map (v, v', q): 1 is neutral.

Reading (printed table): the growth depends on B; a large A (a stiff, collapsing bubble) makes the step
quasi-static and *more* stable for a given B (A = 30: B = 3 grows by < 8 % per step; A = 0: B = 3 by 685 %).
So the coupling step must resolve omega_g (dt <= coupling_cfl / omega_g; at 0.4: <= 1 % per step with the
extrapolation for every A, <= 4 % with the r-z hold, as before the change, where the grid's radiation damps it) and need not resolve omega_b, which the old limit omega_c = sqrt(omega_b^2 +
omega_g^2) did, holding the whole flow at omega_b ~ 1e9-1e10 1/s during every sub-grid collapse.
Usage: python tools/nuclei_coupling_stability.py
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def one_step(A: float, B: float, extrapolate: bool) -> np.ndarray:
    """The map (v, v', q)_n -> (v, v', q)_{n+1} of the lagged scheme (h = 1)."""
    M = np.zeros((4, 4))  # z = (v, v', q, dq/ds), dq/ds constant over the step
    M[0, 1], M[1, 0], M[1, 2], M[2, 3] = 1.0, -A * A, -1.0, 1.0
    E = expm(M)
    cols = []
    for k in range(3):
        v, w, q = np.eye(3)[k]
        a = -A * A * v - q
        q1 = q + B * B * (w + (0.5 * a if extrapolate else 0.0))
        y = E @ np.array([v, w, q, q1 - q])
        cols.append([y[0], y[1], q1])
    return np.array(cols).T


def growth(A: float, B: float, extrapolate: bool) -> float:
    return float(max(abs(np.linalg.eigvals(one_step(A, B, extrapolate)))))


def main() -> None:
    As = [0, 0.3, 1, 2, 5, 10, 30, 100]
    Bs = [0.1, 0.2, 0.3, 0.4, 0.6, 1.0, 1.5, 2, 3, 5, 10]
    for ex in (True, False):
        print(f"\nrate {'extrapolated (3D)' if ex else 'held (r-z)'}: growth per step; rows A = omega_b dt, "
              "columns B = omega_g dt")
        print("A \\ B " + "".join(f"{b:>8}" for b in Bs))
        for A in As:
            print(f"{A:>5} " + "".join(f"{growth(A, b, ex):8.3f}" for b in Bs))


if __name__ == "__main__":
    main()
