"""Start the compressible r-z solver from an axisymmetric BEM bubble (the paper's incompressible /
compressible link, section 3.1.2).

The BEM hand-off state (gpucav.contracts.HandoffState) gives the meridian nodes (r, z) of the bubble,
the bubble pressure, ``field(points) -> (u_r, u_z, p)``: the potential-flow velocity (gradient of
the boundary-integral potential) and the unsteady-Bernoulli pressure at liquid points, the
meridian spline sampled densely by the BEM (a polygon closed along the axis, surface points with
their velocity) and the gas reference (p_gas0 in V0, vapour pressure).  From it:

* gas volume fraction: the bubble is the region enclosed by the polygon of the meridian spline
  closed along the axis.  Cells that the contour crosses (and their neighbours) are sampled on ``sub x sub`` points
  weighted by r (the r-z volume element); other cells are 0 or 1 by their centre.  The resulting gas
  volume 2 pi sum(alpha r_c dr dz) is compared with the BEM volume in ``HandoffReport``.
* gas: one uniform polytropic state at the BEM bubble pressure (gas + vapour), density from mass
  conservation, rho_g = rho_g0 V0 / V, with rho_g0 the ideal-gas density of air at the BEM's initial
  gas pressure and ``GAS_TEMPERATURE0``, plus the saturated vapour density (the gas inertia is
  negligible; its pressure is what matters).
* liquid: velocity and pressure from the BEM field at cell centres outside the bubble, evaluated
  exactly in a box around the bubble and, further out, on a coarser set of points interpolated
  bilinearly (the far field of a bubble is smooth); density from Tillotson at that pressure on the
  reference energy (water at rest thermodynamically, the same convention as the case initial states).
* cells whose centre is inside the bubble take the velocity of the nearest surface node.

The per-phase states go into conserved variables and the solver's own pressure relaxation then
brings each mixed cell to one pressure.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from ..contracts import HandoffState

log = logging.getLogger(__name__)

GAS_TEMPERATURE0 = 293.15  # temperature of the nucleus gas at R0, for its reference density [K]
GAS_CONSTANT_AIR = 287.05  # specific gas constant of air [J/(kg K)]
GAS_CONSTANT_VAPOUR = 461.5  # specific gas constant of water vapour [J/(kg K)]
SUBSAMPLES = 8  # per axis, in cells crossed by the bubble contour
EXACT_BOX = 3.0  # field evaluated exactly within this many R_eq of the bubble (beyond: coarse + interpolation)
COARSE_STRIDE = 4  # far field: every 4th cell centre per axis is evaluated exactly
NEAR_SURFACE = 1.0  # liquid points closer than this many BEM element lengths get the blended field


@dataclass
class HandoffReport:
    """What the hand-off did (logged, and returned to tests / summaries)."""

    t: float  # hand-off time [s]
    bem_volume: float  # BEM bubble volume [m^3]
    gas_volume: float  # sum over cells of alpha_gas * volume [m^3]
    p_bubble: float  # gas pressure put in the bubble [Pa]
    rho_gas: float  # gas density [kg/m^3]
    jet_tip_velocity: float  # BEM axial tip speed toward the wall [m/s]
    exact_points: int  # liquid cell centres evaluated by the BEM integrals
    interpolated_points: int  # liquid cell centres interpolated from the coarse evaluation
    seconds: float  # wall-clock time of the hand-off [s]

    @property
    def volume_error(self) -> float:
        return self.gas_volume / self.bem_volume - 1.0


# ------------------------------------------------------------------ geometry
def polygon_volume(pr: np.ndarray, pz: np.ndarray) -> float:
    """Volume of the solid of revolution of a closed (r, z) polygon (Pappus, exact for straight edges)."""
    r1, z1 = pr, pz
    r2, z2 = np.roll(pr, -1), np.roll(pz, -1)
    # int over an edge of pi r^2 dz with r linear in the edge parameter
    return float(abs(np.sum(np.pi * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0 * (z2 - z1))))


def gas_fraction(grid, pr: np.ndarray, pz: np.ndarray, sub: int = SUBSAMPLES) -> np.ndarray:
    """Gas volume fraction (nj, ni) of the polygon's solid of revolution on an r-z grid."""
    from matplotlib.path import Path  # lazy (as scipy below): only hand-off runs pay the import

    path = Path(np.c_[pr, pz], closed=True)
    fr, fz = grid.faces[0], grid.faces[1]
    rc, zc = grid.centers(0), grid.centers(1)
    ni, nj = rc.size, zc.size
    R, Z = np.meshgrid(rc, zc)  # (nj, ni)
    alpha = path.contains_points(np.c_[R.ravel(), Z.ravel()]).reshape(nj, ni).astype(float)
    # cells the contour passes through: every dense polygon vertex and edge midpoint marks its cell
    mr = np.concatenate([pr, 0.5 * (pr + np.roll(pr, -1))])
    mz = np.concatenate([pz, 0.5 * (pz + np.roll(pz, -1))])
    ii = np.clip(np.searchsorted(fr, mr) - 1, 0, ni - 1)
    jj = np.clip(np.searchsorted(fz, mz) - 1, 0, nj - 1)
    mark = np.zeros((nj, ni), bool)
    mark[jj, ii] = True
    grow = mark.copy()  # one-cell dilation, so a contour vertex-free crossing cannot be missed
    grow[1:] |= mark[:-1]
    grow[:-1] |= mark[1:]
    grow[:, 1:] |= mark[:, :-1]
    grow[:, :-1] |= mark[:, 1:]
    cj, ci = np.nonzero(grow)
    o = (np.arange(sub) + 0.5) / sub
    sr = fr[ci][:, None, None] + np.diff(fr)[ci][:, None, None] * o[None, None, :]
    sz = fz[cj][:, None, None] + np.diff(fz)[cj][:, None, None] * o[None, :, None]
    sr, sz = np.broadcast_arrays(sr, sz)
    inside = path.contains_points(np.c_[sr.ravel(), sz.ravel()]).reshape(sr.shape)
    w = sr  # r weight of the r-z volume element
    alpha[cj, ci] = (inside * w).sum(axis=(1, 2)) / w.sum(axis=(1, 2))
    return alpha


# ------------------------------------------------------------------ EOS helpers
def density_at_pressure(m, p: np.ndarray, iterations: int = 40) -> np.ndarray:
    """Vectorised rho with p_ref(rho) = p on the reference energy (Tillotson water at rest): Newton in rho.

    p_ref is strictly increasing (B^2 < 3 A C for the paper's water), so Newton from rho_ref converges;
    the iteration is safeguarded to stay in (0.5, 3) rho_ref.
    """
    p = np.asarray(p, dtype=float)
    rho = np.full_like(p, m.rho_ref)
    for _ in range(iterations):
        f = m.p_ref(rho) - p
        d = m.dp_ref(rho)
        step = f / d
        rho = np.clip(rho - step, 0.5 * m.rho_ref, 3.0 * m.rho_ref)
        if np.max(np.abs(step)) < 1e-13 * m.rho_ref:
            break
    return rho


# ------------------------------------------------------------------ field evaluation
def _evaluate(field, pts: np.ndarray, chunk: int) -> np.ndarray:
    out = np.empty((pts.shape[0], 3))
    for a in range(0, pts.shape[0], chunk):
        ur, uz, p = field(pts[a:a + chunk])
        out[a:a + chunk] = np.c_[ur, uz, p]
    return out


def _near_surface_fields(state: HandoffState, pts: np.ndarray, chunk: int, near_factor: float = NEAR_SURFACE):
    """BEM field at liquid points; within ``near_factor`` element lengths of the surface, a blend.

    Very close to the surface the field integrals lose accuracy (the potential is linear on elements
    while the geometry is a spline, so a point at a small fraction of an element length sees the
    mismatch).  There the velocity is interpolated along the surface normal between the surface
    velocity of the BEM (d = 0) and the field at d = delta (one element length out), and the pressure
    between the bubble pressure (the fluid model's interface condition, no surface tension) and the
    field pressure at d = delta.
    """
    from scipy.spatial import cKDTree

    sp, sv, seg = state.surface_points, state.surface_velocity, state.surface_element_length
    d, k = cKDTree(sp).query(pts)
    delta = near_factor * seg[k]
    close = d < delta
    out = np.empty((pts.shape[0], 3))
    far = ~close
    out[far] = _evaluate(state.field, pts[far], chunk)
    if close.any():
        xs = sp[k[close]]
        dirn = pts[close] - xs
        nrm = np.linalg.norm(dirn, axis=1)
        dirn = dirn / np.maximum(nrm, 1e-300)[:, None]
        xd = xs + delta[close][:, None] * dirn
        xd[:, 0] = np.abs(xd[:, 0])
        fd = _evaluate(state.field, xd, chunk)
        w = (d[close] / delta[close])[:, None]
        out[close, :2] = (1 - w) * sv[k[close]] + w * fd[:, :2]
        out[close, 2] = (1 - w[:, 0]) * float(state.p_bubble) + w[:, 0] * fd[:, 2]
    return out


def liquid_fields(state: HandoffState, grid, outside: np.ndarray, *, chunk: int = 1024,
                  exact_box: float = EXACT_BOX, stride: int = COARSE_STRIDE):
    """(u_r, u_z, p) at the cell centres marked ``outside`` (nj, ni); NaN elsewhere.

    Exact BEM field evaluation in the box of ``exact_box`` R_eq around the bubble (blended next to
    the surface, see _near_surface_fields); beyond it, exact on every ``stride``-th cell centre (plus
    the last row/column) and bilinear interpolation in between.
    """
    rc, zc = grid.centers(0), grid.centers(1)
    R, Z = np.meshgrid(rc, zc)
    r, z, Req = state.r, state.z, state.R_eq
    zmid = 0.5 * (np.max(z) + np.min(z))
    box = (R <= np.max(r) + exact_box * Req) & (np.abs(Z - zmid) <= 0.5 * np.ptp(z) + exact_box * Req)
    out = np.full((3,) + R.shape, np.nan)
    near = outside & box
    out[:, near] = _near_surface_fields(state, np.c_[R[near], Z[near]], chunk).T
    far = outside & ~box
    n_exact, n_interp = int(near.sum()), 0
    if far.any():
        from scipy.interpolate import RegularGridInterpolator

        si = np.unique(np.r_[np.arange(0, rc.size, stride), rc.size - 1])
        sj = np.unique(np.r_[np.arange(0, zc.size, stride), zc.size - 1])
        CR, CZ = np.meshgrid(rc[si], zc[sj])
        cvals = _evaluate(state.field, np.c_[CR.ravel(), CZ.ravel()], chunk).reshape(sj.size, si.size, 3)
        for c in range(3):
            f = RegularGridInterpolator((zc[sj], rc[si]), cvals[..., c], method="linear")
            out[c, far] = f(np.c_[Z[far], R[far]])
        n_exact += cvals.shape[0] * cvals.shape[1]
        n_interp = int(far.sum())
    return out, n_exact, n_interp


# ------------------------------------------------------------------ the hand-off
def handoff_conserved(solver, state: HandoffState, *, gas: int, liquid: int, rho_gas: float, t: float,
                      sub: int = SUBSAMPLES, chunk: int = 1024):
    """Interior conserved variables q (nvar, 1, nj, ni) of the r-z solver from a BEM hand-off state."""
    t0 = time.perf_counter()
    g, mats, n = solver.grid, solver.mats, solver.nmat
    if g.geometry != "2d_axisymmetric":
        raise ValueError("fluid: the BEM hand-off needs a 2d_axisymmetric grid")
    eps = solver.cfg.alpha_min
    pr, pz = state.polygon_r, state.polygon_z
    ag = np.clip(gas_fraction(g, pr, pz, sub), 0.0, 1.0)
    rc, zc = g.centers(0), g.centers(1)
    R, Z = np.meshgrid(rc, zc)
    from matplotlib.path import Path

    inside_c = Path(np.c_[pr, pz], closed=True).contains_points(np.c_[R.ravel(), Z.ravel()]).reshape(R.shape)
    fields, n_exact, n_interp = liquid_fields(state, g, ~inside_c, chunk=chunk)
    ur, uz, pl = fields
    # centres inside the bubble: nearest surface node velocity, bubble pressure
    if inside_c.any():
        sr, sz = np.asarray(state.r), np.asarray(state.z)
        d2 = (R[inside_c][:, None] - sr[None]) ** 2 + (Z[inside_c][:, None] - sz[None]) ** 2
        k = np.argmin(d2, axis=1)
        ur[inside_c] = np.asarray(state.u_r)[k]
        uz[inside_c] = np.asarray(state.u_z)[k]
        pl[inside_c] = state.p_bubble
    pg = float(state.p_bubble)
    alpha = np.full((n,) + R.shape, eps)
    alpha[gas] = np.clip(ag, eps, 1.0 - (n - 1) * eps)
    alpha[liquid] = 1.0 - alpha[gas] - (n - 2) * eps
    rho = np.stack([np.full(R.shape, mats[m].rho_ref) for m in range(n)])
    pm = np.stack([np.full(R.shape, pg) for _ in range(n)])
    rho[gas] = rho_gas
    pm[liquid] = pl
    # a trace of gas (alpha_min) in liquid cells sits at the liquid pressure, so that the relaxation
    # leaves the liquid's Bernoulli pressure alone there
    pm[gas] = np.where(ag > 1e-6, pg, pl)
    rho[liquid] = density_at_pressure(mats[liquid], pl)
    for m in range(n):
        if m not in (gas, liquid):
            rho[m] = density_at_pressure(mats[m], pm[m]) if mats[m].A else rho_gas
    mass = alpha * rho
    rho_mix = mass.sum(axis=0)
    rhoe = np.stack([mass[m] * mats[m].energy(rho[m], pm[m]) for m in range(n)])
    u = np.stack([ur, uz])
    mom = rho_mix[None] * u
    E = rhoe.sum(axis=0) + 0.5 * rho_mix * (u * u).sum(axis=0)
    q = np.concatenate([alpha, mass, rhoe, mom, E[None]], axis=0)[:, None]  # (nvar, 1, nj, ni)
    vol = g.cell_volumes()[0] * 2.0 * math.pi
    rep = HandoffReport(t=t, bem_volume=4.0 / 3.0 * math.pi * state.R_eq ** 3,
                        gas_volume=float((ag * vol).sum()), p_bubble=pg, rho_gas=rho_gas,
                        jet_tip_velocity=float(state.jet_tip_velocity), exact_points=n_exact,
                        interpolated_points=n_interp, seconds=time.perf_counter() - t0)
    return q, rep


def gas_reference_density(state: HandoffState) -> tuple[float, float, float]:
    """(rho_g0 [kg/m^3], V0 [m^3], rho_v [kg/m^3]) of the BEM bubble content.

    The nucleus gas is air at GAS_TEMPERATURE0 and the BEM's initial gas pressure (state.p_gas0) in
    the initial volume V0 (state.V0) (its mass is conserved: rho = rho_g0 V0 / V); the vapour, which the BEM holds at the
    vapour pressure (evaporating or condensing as the bubble changes), adds its saturated density
    p_v / (R_v T) (0.0173 kg/m^3 for water at 20 C) -- the whole content of a bubble grown 40-fold.
    """
    rho_v = state.p_vapor / (GAS_CONSTANT_VAPOUR * GAS_TEMPERATURE0)
    return state.p_gas0 / (GAS_CONSTANT_AIR * GAS_TEMPERATURE0), state.V0, rho_v


def material_roles(cfg) -> tuple[int, int]:
    """(gas, liquid) material indices: the first ideal gas and the first other material."""
    kinds = [m.eos.value for m in cfg.materials]
    gas = next((i for i, k in enumerate(kinds) if k == "ideal_gas"), None)
    liquid = next((i for i, k in enumerate(kinds) if k != "ideal_gas"), None)
    if gas is None or liquid is None:
        raise ValueError("fluid: the BEM hand-off needs an ideal-gas material and a liquid material")
    return gas, liquid


def axis_jet_tip(prims: dict, grid, gas: int) -> tuple[float, float]:
    """(z_tip [m], jet speed toward the wall [m/s]) on the first cell column (next to the axis).

    The gas on the axis spans [z_bottom, z_tip] below the re-entrant jet; the tip is where the gas
    fraction falls through 1/2 at the top of the lowest gas run (linear interpolation), and the jet
    speed is -u_z of the first cell above it whose liquid fraction is >= 1/2.
    """
    a = prims["alpha"][gas][0, :, 0]
    uz = prims["u"][1][0, :, 0]
    zc = grid.centers(1)
    gas_cells = np.nonzero(a >= 0.5)[0]
    if gas_cells.size == 0:
        return math.nan, math.nan
    j = gas_cells[0]
    while j + 1 < a.size and a[j + 1] >= 0.5:
        j += 1
    if j + 1 >= a.size:
        return math.nan, math.nan
    s = (a[j] - 0.5) / (a[j] - a[j + 1])
    return float(zc[j] + s * (zc[j + 1] - zc[j])), float(-uz[j + 1])


__all__ = ["HandoffReport", "polygon_volume", "gas_fraction", "density_at_pressure",
           "liquid_fields", "handoff_conserved", "gas_reference_density", "material_roles", "axis_jet_tip",
           "GAS_TEMPERATURE0", "GAS_CONSTANT_AIR", "GAS_CONSTANT_VAPOUR", "enable_handoff", "first_impact_peak"]


def first_impact_peak(t: np.ndarray, p: np.ndarray, window: float = 2e-9) -> tuple[float, float]:
    """(p [Pa], t [s]) of the first local maximum (over +-``window``) of a wall-pressure history that
    reaches half its overall peak: the jet-impact hump, ahead of the ringing that follows it."""
    t, p = np.asarray(t, float), np.asarray(p, float)
    half = 0.5 * float(np.max(p))
    for i in np.nonzero(p >= half)[0]:
        if p[i] >= np.max(p[np.abs(t - t[i]) <= window]):
            return float(p[i]), float(t[i])
    k = int(np.argmax(p))
    return float(p[k]), float(t[k])


def enable_handoff(sim) -> bool:
    """Switch a built Simulation to the BEM -> fluid hand-off (False if it lacks a BEM or fluid module).

    ``build_simulation`` does this itself when ``case.bem.handoff_to_fluid`` is true; this is for a
    Simulation built from a case without it.  A BEM module without ``handoff_ready`` gets one on the
    instance (the trigger has fired when ``handoff_state()`` is not None).
    """
    if sim.fluid is None or sim.bem is None:
        return False
    if not callable(getattr(sim.bem, "handoff_ready", None)):
        bem = sim.bem
        bem.handoff_ready = lambda: bem.handoff_state() is not None
    sim.handoff = True
    return True
