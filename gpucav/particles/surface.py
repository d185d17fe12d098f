"""Body surfaces: quadrature, pressure probes and the integration of the wetted-surface traction (eq. 24, 26).

F = sum_i A_i t_i, M = sum_i A_i (x_i - X) x t_i with t = -p n + (mu (G + G^T) - 2/3 mu tr(G) I) n, G = grad u.

Quadrature (body frame, exact for polynomials of the stated degree, so a linear pressure integrates to
F = -V grad p exactly): cube faces n x n Gauss-Legendre points (degree 2n-1 per direction); sphere
Gauss-Legendre in cos(theta) times 2n uniform azimuths; a 2D planar square n Gauss points per edge, a
circle 4n uniform points, both times the prism depth; the r-z sphere n Gauss points in cos(theta) with
ring areas 2 pi R^2 w.

Probes: the immersed body smears its surface over about one cell (Brinkman solid fraction), so the
pressure on the surface is extrapolated from the liquid outside that layer, p_s = 2 p(x + d n) - p(x + 2 d n)
(d = probe_offset cells), exact for a linear field; the velocity gradient is taken at x + d n.  Film
model: a cube face lying on the wall (facing it and closer than 2 d) is wetted by a thin liquid film
at the local pressure, taken as the linear interpolation across the face between the liquid pressures just
outside its edges at the wall (2D: the two edges; 3D: the mean of the interpolations in the two face
directions); without it the liquid's pressure would press a dry face on the wall (see issue 15).  Probe
heights are kept at least half a wall cell above the wall.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .rigid import cross


@dataclass
class Surface:
    """Body-frame quadrature of one body surface."""

    points: np.ndarray  # (Q, 3) [m]
    normals: np.ndarray  # (Q, 3) outward unit normals
    areas: np.ndarray  # (Q,) [m^2] (planar: times the depth; r-z: ring areas)
    face: np.ndarray  # (Q,) cube face 2 a + (sign > 0), -1 for a sphere
    local: np.ndarray  # (Q, 2) face-local coordinates in [-1, 1]
    half: float  # half edge / radius [m]


def _gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n)


def surface_quadrature(shape: str, size: float, geometry: str = "3d", n: int = 6) -> Surface:
    """Quadrature of a cube (edge size) or sphere (diameter size) in the given grid geometry."""
    h = 0.5 * size
    xg, wg = _gauss(n)
    pts, nrm, area, face, loc = [], [], [], [], []
    if shape == "cube" and geometry == "3d":
        for a in range(3):
            b, c = [k for k in range(3) if k != a]
            for s in (-1.0, 1.0):
                for iu, u in enumerate(xg):
                    for iv, v in enumerate(xg):
                        p = np.zeros(3)
                        p[a], p[b], p[c] = s * h, u * h, v * h
                        nn = np.zeros(3)
                        nn[a] = s
                        pts.append(p), nrm.append(nn), area.append(h * h * wg[iu] * wg[iv])
                        face.append(2 * a + (s > 0)), loc.append((u, v))
    elif shape == "cube" and geometry == "2d_planar":
        for a in range(2):
            b = 1 - a
            for s in (-1.0, 1.0):
                for iu, u in enumerate(xg):
                    p = np.zeros(3)
                    p[a], p[b] = s * h, u * h
                    nn = np.zeros(3)
                    nn[a] = s
                    pts.append(p), nrm.append(nn), area.append(h * wg[iu] * size)
                    face.append(2 * a + (s > 0)), loc.append((u, 0.0))
    elif shape == "sphere" and geometry == "3d":
        m = 2 * n
        for iu, mu in enumerate(xg):
            st = math.sqrt(1 - mu * mu)
            for k in range(m):
                ph = 2 * math.pi * (k + 0.5) / m
                nn = np.array([st * math.cos(ph), st * math.sin(ph), mu])
                pts.append(h * nn), nrm.append(nn), area.append(h * h * wg[iu] * 2 * math.pi / m)
                face.append(-1), loc.append((0.0, 0.0))
    elif shape == "sphere" and geometry == "2d_planar":
        m = 4 * n
        for k in range(m):
            ph = 2 * math.pi * (k + 0.5) / m
            nn = np.array([math.cos(ph), math.sin(ph), 0.0])
            pts.append(h * nn), nrm.append(nn), area.append(h * 2 * math.pi / m * size)
            face.append(-1), loc.append((0.0, 0.0))
    elif shape == "sphere" and geometry == "2d_axisymmetric":
        for iu, mu in enumerate(xg):  # world index 0 = r, 1 = z (the axis)
            nn = np.array([math.sqrt(1 - mu * mu), mu, 0.0])
            pts.append(h * nn), nrm.append(nn), area.append(2 * math.pi * h * h * wg[iu])
            face.append(-1), loc.append((0.0, 0.0))
    else:
        raise ValueError(f"particles: no {shape} surface for geometry {geometry!r}")
    return Surface(np.array(pts), np.array(nrm), np.array(area), np.array(face), np.array(loc), h)


@dataclass
class ProbePlan:
    """Where to sample the fluid for one body, and how the samples combine into surface pressures."""

    x: np.ndarray  # (Q, 3) world quadrature points
    n: np.ndarray  # (Q, 3) world normals
    probes: np.ndarray  # (K, 3) probe points (first Q: the gradient probes x + d n)
    rows: np.ndarray  # (T,) quadrature index of each weight
    cols: np.ndarray  # (T,) probe index
    weights: np.ndarray  # (T,)
    viscous: np.ndarray  # (Q,) 1 where the viscous traction applies (not on film points)


def probe_plan(s: Surface, X: np.ndarray, R: np.ndarray, d: float, *, geometry: str = "3d", wall_axis: int = 2,
               wall: float | None = 0.0, h_wall: float = 0.0) -> ProbePlan:
    """Probe points and weights of one body at centre X with rotation R (body -> world), probe step d [m]."""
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
            probes.append(_film_probes(s, X, R, d, x[idx, wall_axis], a, sign, s.local[idx], geometry, wall_axis))
            dirs = 2 if geometry == "3d" else 1
            frac = 0.5 * (s.local[idx, :dirs] + 1.0)  # (F, dirs): across the face in each direction
            w = np.stack([1.0 - frac, frac], axis=-1) / dirs  # (F, dirs, 2): the low and the high edge
            rows.append(np.repeat(idx, 2 * dirs))
            cols.append(2 * Q + np.arange(w.size))
            wts.append(w.reshape(-1))
    P = np.concatenate(probes)
    if wall is not None:
        P[:, wall_axis] = np.maximum(P[:, wall_axis], wall + 0.5 * h_wall)
    if geometry == "2d_axisymmetric":
        P[:, 0] = np.abs(P[:, 0])
    return ProbePlan(x, nw, P, np.concatenate(rows), np.concatenate(cols), np.concatenate(wts), visc)


def _film_probes(s: Surface, X: np.ndarray, R: np.ndarray, d: float, x_wall: np.ndarray, a: np.ndarray,
                 sign: np.ndarray, uv: np.ndarray, geometry: str, wall_axis: int) -> np.ndarray:
    """(F * dirs * 2, 3) film probes of F film points on faces of normal axis a (body frame) and sign: per point,
    per face direction e (3D: the two other axes in increasing order; planar: the other in-plane axis), the
    liquid just outside the low and the high edge, at the point's position along the other direction
    (3D), no lower than the point itself (x_wall: its wall-axis coordinate).  Same order and the same
    float operations as a loop over points, directions and edges."""
    cf = X + R[:, a].T * sign[:, None] * s.half  # (F, 3) face centres
    if geometry == "3d":
        dirs = 2
        o0, o1 = np.where(a == 0, 1, 0), np.where(a == 2, 1, 2)  # the other two axes, increasing
        t = np.stack([R[:, o0].T, R[:, o1].T], axis=1)  # (F, 2, 3): direction e's edge normal
        tt = t[:, ::-1]  # the other direction's
        base = cf[:, None, :] + (uv[:, ::-1] * s.half)[..., None] * tt  # (F, 2, 3)
    else:
        dirs = 1
        t = R[:, 1 - a].T[:, None, :]  # (F, 1, 3)
        base = cf[:, None, :]
    step = np.array([-1.0, 1.0]) * (s.half + d)  # the low and the high edge
    pt = base[:, :, None, :] + step[None, None, :, None] * t[:, :, None, :]  # (F, dirs, 2, 3)
    pt[..., wall_axis] = np.maximum(x_wall[:, None, None], pt[..., wall_axis])
    return pt.reshape(-1, 3)


def integrate(plan: ProbePlan, s: Surface, X: np.ndarray, p_probe: np.ndarray, mu_probe: np.ndarray | None = None,
              grad_probe: np.ndarray | None = None, *, geometry: str = "3d") -> tuple[np.ndarray, np.ndarray]:
    """Force [N] and moment about X [N m] from probe samples (p (K,), mu (K,), grad (K, 3, 3) du_c/dx_b)."""
    Q = len(plan.x)
    p = np.zeros(Q)
    np.add.at(p, plan.rows, plan.weights * p_probe[plan.cols])
    t = -p[:, None] * plan.n
    if mu_probe is not None and grad_probe is not None:
        # velocity gradient extrapolated to the surface from the two normal probes at d and 2 d, like the
        # pressure (second order for a smooth field; the first probe alone reads the stress a cell out, which
        # on a 10 um sphere at 3 cells per radius is ~30 % low); the viscosity is the first probe's
        G = 2.0 * grad_probe[:Q] - grad_probe[Q:2 * Q]
        mu = (mu_probe[:Q] * plan.viscous)[:, None, None]
        tr = np.trace(G, axis1=1, axis2=2)[:, None, None]
        tau = mu * (G + np.swapaxes(G, 1, 2)) - 2.0 / 3.0 * mu * tr * np.eye(3)
        t = t + (tau @ plan.n[..., None])[..., 0]
    f = s.areas[:, None] * t
    F = f.sum(axis=0)
    M = cross(plan.x - X, f).sum(axis=0)
    if geometry == "2d_axisymmetric":  # rings: only the axial force survives
        F = np.array([0.0, F[1], 0.0])
        M = np.zeros(3)
    elif geometry == "2d_planar":
        F[2] = 0.0
        M[:2] = 0.0
    return F, M


__all__ = ["Surface", "ProbePlan", "surface_quadrature", "probe_plan", "integrate"]
