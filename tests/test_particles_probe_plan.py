"""probe_plan's film probes (surface.py, vectorised for issue 15's host time) against the loop they replaced.

The reference below is the loop over film points, face directions and edges of probe_plan before the
vectorisation (main 6db2883), kept verbatim except for its name.  The new plan must equal it bitwise
(probes, rows, cols, weights, viscous flags): integrate() sums the weights with np.add.at in row order, so
equal arrays give bitwise equal loads.  Tolerance: none (array_equal).
"""
from __future__ import annotations

import numpy as np
import pytest

from gpucav.particles.rigid import quat_from_rotvec, quat_to_matrix
from gpucav.particles.surface import ProbePlan, probe_plan, surface_quadrature


def reference_plan(s, X, R, d, *, geometry="3d", wall_axis=2, wall=0.0, h_wall=0.0):
    x = X + s.points @ R.T
    nw = s.normals @ R.T
    Q = len(x)
    y1, y2 = x + d * nw, x + 2 * d * nw
    probes = [y1, y2]
    rows = [np.arange(Q), np.arange(Q)]
    cols = [np.arange(Q), Q + np.arange(Q)]
    wts = [np.full(Q, 2.0), np.full(Q, -1.0)]
    visc = np.ones(Q)
    if wall is not None:
        film = (s.face >= 0) & (nw[:, wall_axis] < -0.7) & (x[:, wall_axis] - wall < 2 * d)
        idx = np.nonzero(film)[0]
        if len(idx):
            wts[0][idx] = 0.0
            wts[1][idx] = 0.0
            visc[idx] = 0.0
            a = s.face[idx] // 2
            sign = np.where(s.face[idx] % 2 == 1, 1.0, -1.0)
            dirs = 2 if geometry == "3d" else 1
            k0 = 2 * Q
            extra = []
            for j, qi in enumerate(idx):
                ax = int(a[j])
                others = [k for k in range(3) if k != ax] if geometry == "3d" else [1 - ax, 2]
                cf = X + R[:, ax] * sign[j] * s.half
                u, v = s.local[qi]
                uv = (u, v)
                for e in range(dirs):
                    t = R[:, others[e]]
                    tt = R[:, others[1 - e]] if dirs == 2 else np.zeros(3)
                    base = cf + uv[1 - e] * s.half * tt if dirs == 2 else cf
                    frac = 0.5 * (uv[e] + 1.0)
                    for side, wgt in ((-1.0, 1.0 - frac), (1.0, frac)):
                        pt = base + side * (s.half + d) * t
                        pt[wall_axis] = max(x[qi, wall_axis], pt[wall_axis])
                        extra.append(pt)
                        rows.append(np.array([qi]))
                        cols.append(np.array([k0 + len(extra) - 1]))
                        wts.append(np.array([wgt / dirs]))
            probes.append(np.array(extra))
    P = np.concatenate(probes)
    if wall is not None:
        P[:, wall_axis] = np.maximum(P[:, wall_axis], wall + 0.5 * h_wall)
    if geometry == "2d_axisymmetric":
        P[:, 0] = np.abs(P[:, 0])
    return ProbePlan(x, nw, P, np.concatenate(rows), np.concatenate(cols), np.concatenate(wts), visc)


def _poses(geometry, rng, n):
    """Cube poses on and near the wall: unrotated, tilted about every axis, and random small rotations."""
    out = [np.zeros(3)]
    for k in range(n):
        r = rng.normal(size=3) * rng.choice([0.02, 0.2, 0.6])
        if geometry == "2d_planar":
            r[:2] = 0.0
        out.append(r)
    for ax in range(3 if geometry == "3d" else 1):
        r = np.zeros(3)
        r[ax if geometry == "3d" else 2] = 0.3
        out.append(r)
    return out


@pytest.mark.parametrize("geometry,wall_axis,n", [("3d", 2, 6), ("3d", 2, 3), ("2d_planar", 1, 6)])
def test_film_probes_bitwise_equal_to_the_loop(geometry, wall_axis, n):
    rng = np.random.default_rng(15)
    edge = 13e-6
    s = surface_quadrature("cube", edge, geometry, n)
    films = 0
    for rv in _poses(geometry, rng, 12):
        R = quat_to_matrix(quat_from_rotvec(rv[None, :]))[0]
        for lift in (0.0, 0.3e-6, 3e-6):
            X = np.array([23.7e-6, 0.0, 0.0])
            X[wall_axis] = 0.5 * edge + lift
            for d, h_wall in ((0.8e-6, 0.8e-6), (2.5e-6, 2.5e-6)):
                new = probe_plan(s, X, R, d, geometry=geometry, wall_axis=wall_axis, wall=0.0, h_wall=h_wall)
                old = reference_plan(s, X, R, d, geometry=geometry, wall_axis=wall_axis, wall=0.0, h_wall=h_wall)
                for f in ("x", "n", "probes", "rows", "cols", "weights", "viscous"):
                    a, b = getattr(new, f), getattr(old, f)
                    assert a.dtype == b.dtype and a.shape == b.shape, f
                    assert np.array_equal(a, b), f"{f} differs ({geometry}, rotvec {rv}, lift {lift}, d {d})"
                films += int((old.viscous == 0).sum())
    assert films > 0  # the film branch ran (a face on the wall)
