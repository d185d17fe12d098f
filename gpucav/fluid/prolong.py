"""Start a fluid run from another run's checkpoint on a different grid (``gpucav run CASE --init-from CKPT``).

Used for a coarse-grid spin-up (ordinary LES practice): run the flow to a developed state on a coarse grid,
interpolate that state onto the fine grid, and go on there; statistics are taken once the fine grid has
adjusted.  The interpolation works on tensor-product grids with any (stretched) axes.

What is interpolated, per axis linearly between the two nearest source cell centres (trilinear in 3D;
a target centre beyond the source's first or last centre takes that edge cell's value):

* per material m: the volume fraction alpha_m, the partial density alpha_m rho_m and the partial internal
  energy alpha_m rho_m e_m (the model's per-material conserved variables);
* the momentum rho u;
* the mixture internal energy rho e = E - |rho u|^2 / (2 rho); E is rebuilt from it and the kinetic energy
  of the interpolated momentum and density.  Interpolating E itself would turn the kinetic energy of the
  velocity differences across an interpolation stencil into heat: in the shear layer of a 12 cells/D jet
  (neighbour cells ~V0 / 2 = 50 m/s apart) ~3e5 J/m^3, which the liquid's Grueneisen coupling turns into
  pressure spikes of ~1 bar.

Each value is ``a0 + t (a1 - a0)`` with 0 <= t <= 1: it lies between its two source values (to one
rounding), so the bounds every source cell satisfies carry over (positive densities, 0 <= alpha <= 1 and
sum alpha = 1 to round-off, positive internal energy where the source's is); alpha is clipped to [0, 1]
against that rounding.  A constant state stays bitwise constant (a1 - a0 = 0), and on the source's own grid
(t = 0 exactly) the state is copied bit for bit.  The far-field radiation memory (and its rate) of each side
is interpolated the same way along the side, so the characteristic far field continues without a jump.
Mixed cells are brought to one pressure by the solver's relaxation after the first stage, as after every stage.
Meant for a finer (or equal) target grid; onto a coarser one it samples at the target centres (no averaging,
not conservative).

Not carried (they belong to the source grid's history): wall peak / impulse / shear maps, mean fields,
sampled series and counters; they restart at the checkpoint time t, which is kept (so the nozzle ramp and
disturbances, p_inf(t), the averaging window probes.average_after and the output schedule continue from t).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, fields

import numpy as np

from ..grid import Grid
from ..parallel import whole_from_pieces
from ..schema import ConfigError
from .options import SIDES, Boundary
from .probes import WallMaps, WallShearMaps

log = logging.getLogger(__name__)

__all__ = ["axis_weights", "prolong_axes", "prolong_conserved", "SourceState", "source_state",
           "check_compatible", "init_fluid"]


#: sides that may move inwards (the target domain a part of the source's): open boundaries, not geometry
_OPEN = (Boundary.FAR_FIELD, Boundary.EXTRAPOLATION)


def axis_weights(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(i0, i1, t) for each point of ``dst`` on the increasing points ``src``: the value there is
    a[i0] + t (a[i1] - a[i0]), 0 <= t <= 1.  Points outside [src[0], src[-1]] take the end value
    (clamped); a point equal to a source point gets t = 0 with i0 that point (an exact copy)."""
    src = np.asarray(src, dtype=np.float64)
    dst = np.asarray(dst, dtype=np.float64)
    n = len(src)
    if n == 1:
        z = np.zeros(len(dst), dtype=np.int64)
        return z, z, np.zeros(len(dst))
    x = np.clip(dst, src[0], src[-1])
    i0 = np.clip(np.searchsorted(src, x, side="right") - 1, 0, n - 1)
    i1 = np.minimum(i0 + 1, n - 1)
    span = src[i1] - src[i0]
    t = np.where(i1 > i0, (x - src[i0]) / np.where(span > 0, span, 1.0), 0.0)
    return i0, i1, np.clip(t, 0.0, 1.0)


def prolong_axes(a: np.ndarray, src: list[np.ndarray], dst: list[np.ndarray]) -> np.ndarray:
    """``a`` (float64, its last len(src) dimensions on the points ``src``, one array per dimension in order)
    interpolated to the points ``dst``: one linear pass per dimension, last dimension first."""
    out = np.asarray(a, dtype=np.float64)
    nd = len(src)
    for k in range(nd - 1, -1, -1):
        axis = out.ndim - nd + k
        i0, i1, t = axis_weights(src[k], dst[k])
        shape = [1] * out.ndim
        shape[axis] = len(t)
        a0 = np.take(out, i0, axis=axis)
        a1 = np.take(out, i1, axis=axis)
        out = a0 + t.reshape(shape) * (a1 - a0)
    return out


def _centres(grid: Grid) -> list[np.ndarray]:
    """Cell centres of the interior storage axes (k, j, i) = (z, y, x); a missing axis: [0]."""
    return [grid.centers(a) if a < grid.dim else np.zeros(1) for a in (2, 1, 0)]


def prolong_conserved(q: np.ndarray, src: Grid, dst: Grid, nmat: int, dtype) -> np.ndarray:
    """Interior conserved state ``q`` (v, k, j, i) of grid ``src`` on the interior of ``dst`` (see the module
    docstring for what is interpolated); returned as ``dtype``."""
    dim = src.dim
    cs, cd = _centres(src), _centres(dst)
    nvar = 3 * nmat + dim + 1
    if q.shape[0] != nvar:
        raise ValueError(f"state has {q.shape[0]} variables, {nmat} materials in {dim}D need {nvar}")
    mom = slice(3 * nmat, 3 * nmat + dim)

    def kinetic(mass, m):
        return 0.5 * np.sum(np.asarray(m, dtype=np.float64) ** 2, axis=0) / mass

    q64 = np.asarray(q, dtype=np.float64)
    rho = np.sum(q64[nmat: 2 * nmat], axis=0)
    if not (np.all(np.isfinite(q64)) and np.all(rho > 0)):
        raise ValueError("the source state has non-finite values or a cell without mass (a blow-up checkpoint?)")
    k_src = kinetic(rho, q64[mom])
    out = np.empty((nvar,) + dst.interior_shape, dtype=dtype)
    for v in range(nvar - 1):
        val = prolong_axes(q64[v], cs, cd)
        if v < nmat:
            val = np.clip(val, 0.0, 1.0)
        out[v] = val
    rho_d = np.sum(out[nmat: 2 * nmat].astype(np.float64), axis=0)
    k_new = kinetic(rho_d, out[mom])
    # E = (interpolated E) - (interpolated kinetic energy - kinetic energy of the interpolated state): the
    # interpolated internal energy E - K plus the new K, in the order that leaves a constant state's bits alone
    e_tot = prolong_axes(q64[nvar - 1], cs, cd)
    k_lerp = prolong_axes(k_src, cs, cd)
    out[nvar - 1] = e_tot - (k_lerp - k_new)
    if not (np.all(np.isfinite(out)) and np.all(rho_d > 0)):
        raise ValueError("the interpolated state has non-finite values or a cell without mass")
    return out


@dataclass
class SourceState:
    """The fluid of a checkpoint: its grid, interior conserved state (v, k, j, i), time and far-field memory."""

    grid: Grid
    q: np.ndarray
    t: float
    step: int
    memory: dict[str, np.ndarray]
    warnings: list[str] = field(default_factory=list)  # what differs and is allowed (check_compatible)


def source_state(state: dict[str, np.ndarray], fluid_cfg) -> SourceState:
    """The fluid part of a checkpoint's ``state`` (h5.read_checkpoint) with the source case's FluidConfig;
    an MPI checkpoint's pieces are joined.  ValueError when the fluid state is missing or malformed."""
    grid = Grid.from_axes(fluid_cfg.axes, fluid_cfg.geometry.value, halo=0)
    if "fluid/block_pieces" in state:
        q = whole_from_pieces(grid, state["fluid/block_pieces"], np.float64)
    elif "fluid/q" in state:
        q = np.asarray(state["fluid/q"])
    else:
        raise ValueError("the checkpoint holds no fluid state (fluid/q)")
    nint = grid.interior_shape
    if q.ndim != 4 or any((s - n) % 2 or s < n for s, n in zip(q.shape[1:], nint)):
        raise ValueError(f"fluid/q has shape {q.shape}, which does not fit the checkpoint's grid {nint}")
    h = [(s - n) // 2 for s, n in zip(q.shape[1:], nint)]
    q = q[:, h[0]: h[0] + nint[0], h[1]: h[1] + nint[1], h[2]: h[2] + nint[2]]
    memory = {k[len("fluid/"):]: np.asarray(v) for k, v in state.items() if k.startswith("fluid/ff_")}
    return SourceState(grid, np.ascontiguousarray(q), float(state["sim/t"]), int(state.get("sim/step", 0)), memory)


def check_compatible(dst_cfg, src_cfg, src_grid: Grid, dst_grid: Grid) -> list[str]:
    """ConfigError naming the field unless the target fluid can start from the source's: same geometry
    (mode, boundary kind and, but for open sides, position of every side, the orifice), same materials, and
    the target domain inside the source's.  Returns warnings (inflow_changes)."""
    problems = []
    if dst_cfg.geometry != src_cfg.geometry:
        problems.append(f"fluid.geometry: the checkpoint's is {src_cfg.geometry.value!r}, this case's "
                        f"{dst_cfg.geometry.value!r}")
    else:
        for s in SIDES[: 2 * dst_grid.dim]:
            a, b = src_cfg.boundaries.kind(s), dst_cfg.boundaries.kind(s)
            if a != b:
                problems.append(f"fluid.boundaries.{s}: the checkpoint's is {a.value!r}, this case's {b.value!r} "
                                "(a different geometry)")
        for ax in range(dst_grid.dim):
            fs, fd = src_grid.faces[ax], dst_grid.faces[ax]
            tol = 1e-9 * max(abs(fs[0]), abs(fs[-1]), fs[-1] - fs[0])
            if fd[0] < fs[0] - tol or fd[-1] > fs[-1] + tol:
                problems.append(f"fluid.axes[{ax}]: this case's domain [{fd[0]:.6g}, {fd[-1]:.6g}] m is not covered "
                                f"by the checkpoint's [{fs[0]:.6g}, {fs[-1]:.6g}] m")
            for hi in (0, 1):  # a wall, nozzle plate, axis... is part of the geometry: it must stay where it was
                side = SIDES[2 * ax + hi]
                kind = dst_cfg.boundaries.kind(side)
                if kind not in _OPEN and abs(fd[-1 if hi else 0] - fs[-1 if hi else 0]) > tol:
                    problems.append(f"fluid.axes[{ax}]: the {side} side ({kind.value}) is at {fd[-1 if hi else 0]:.6g} m, "
                                    f"the checkpoint's at {fs[-1 if hi else 0]:.6g} m (a different geometry)")
        bs, bd = src_cfg.boundaries, dst_cfg.boundaries
        if Boundary.NOZZLE in [bd.kind(s) for s in SIDES[: 2 * dst_grid.dim]]:
            for name, a, b in (("inflow_radius", bs.inflow_radius, bd.inflow_radius),
                               ("nozzle.center", tuple(bs.nozzle.center), tuple(bd.nozzle.center))):
                if a != b:
                    problems.append(f"fluid.boundaries.{name}: the checkpoint's orifice has {a}, this case's {b} "
                                    "(a different geometry)")
    if len(dst_cfg.materials) != len(src_cfg.materials):
        problems.append(f"fluid.materials: the checkpoint has {len(src_cfg.materials)} materials, this case "
                        f"{len(dst_cfg.materials)}")
    else:
        for i, (a, b) in enumerate(zip(src_cfg.materials, dst_cfg.materials)):
            if a != b:
                problems.append(f"fluid.materials[{i}]: the checkpoint's material {a.name!r} differs from this "
                                f"case's {b.name!r} (the state would not be in equilibrium under another EOS)")
    if dst_cfg.probes.events is not None:
        problems.append("fluid.probes.events: the event statistics and their no-nuclei twin cannot start from "
                        "another grid's checkpoint")
    if problems:
        raise ConfigError([f"--init-from: {p}" for p in problems])
    return inflow_changes(dst_cfg, src_cfg)


def inflow_changes(dst_cfg, src_cfg) -> list[str]:
    """Warnings for inflow / nozzle settings that differ between the checkpoint's case and this one (allowed:
    e.g. the nozzle's theta follows the cells per D).  A changed face velocity makes the inflow's mass flux
    jump at the start: a water-hammer pulse rho c dU that, between a nozzle plate and a wall, stays trapped
    for many acoustic crossings (r-z jet 6 -> 12 cells/D, theta D/2 -> D/4: wall-centre pressure dips to
    -3.4 MPa every 2 D/V0, still +-2 MPa 6 D/V0 later; with theta D/4 in both runs none)."""
    bs, bd = src_cfg.boundaries, dst_cfg.boundaries
    if not any(bd.kind(s) in (Boundary.NOZZLE, Boundary.INFLOW) for s in SIDES):
        return []
    out = []
    for name in ("inflow_speed", "inflow_profile", "inflow_state"):
        if getattr(bs, name) != getattr(bd, name):
            out.append(f"fluid.boundaries.{name}: {getattr(bs, name)!r} in the checkpoint, {getattr(bd, name)!r} here")
    for f in fields(bd.nozzle):
        a, b = getattr(bs.nozzle, f.name), getattr(bd.nozzle, f.name)
        if a != b:
            out.append(f"fluid.boundaries.nozzle.{f.name}: {a!r} in the checkpoint, {b!r} here")
    if out:
        out.append("the inflow's face velocity changes at the start (a water-hammer pulse rho c dU); to avoid it, "
                   "run the source with this case's values (e.g. --set fluid.boundaries.nozzle.theta=...)")
    return out


def _transverse_centres(grid: Grid, axis: int) -> list[np.ndarray]:
    """Cell centres of the (t1, t0) axes of a side normal to ``axis`` (FluidBoundaries.transverse_shape)."""
    c = _centres(grid)  # (z, y, x)
    return {0: [c[0], c[1]], 1: [c[0], c[2]], 2: [c[1], c[2]]}[axis]


def init_fluid(module, src: SourceState) -> None:
    """Replace ``module``'s (a FluidModule just built) state by ``src`` interpolated onto its grid, at time
    src.t; wall maps and statistics start afresh there."""
    sv = module.solver
    grid = sv.grid
    nmat = len(module.cfg.materials)
    q = prolong_conserved(src.q, src.grid, grid, nmat, sv.np_real)
    pad = np.zeros((q.shape[0],) + grid.array_shape, dtype=sv.np_real)
    grid.interior(pad)[...] = q
    module.state.q.assign(pad)
    module.state.t, module.state.step = src.t, 0
    b = sv.boundaries
    if b.ff_memory:
        if "ff_time" in src.memory and all(f"ff_memory_{n}" in src.memory for n in b.ff_memory):
            for name in b.ff_memory:
                ax = SIDES.index(name) // 2
                cs, cd = _transverse_centres(src.grid, ax), _transverse_centres(grid, ax)
                for key, arr in ((f"ff_memory_{name}", b.ff_memory[name]), (f"ff_rate_{name}", b.ff_rate[name])):
                    arr.assign(prolong_axes(src.memory[key], cs, cd).astype(sv.np_real))
            tm = float(src.memory["ff_time"])
            b.memory_time = None if math.isnan(tm) else tm
        else:
            b.reset_memory()
    sv.update_primitives(module.state.q, module.state.t)
    module._prim = None
    if module.wall is not None:
        module.wall = WallMaps(sv, module.wall.side, module.wall.p_ref, module.wall.mode)
        module.wall.accumulate(0.0)
    if module.shear is not None:
        module.shear = WallShearMaps(sv, module.shear.side)
        module.shear.accumulate(0.0)
    log.info("fluid: started from a checkpoint at t = %.6e s, grid %s -> %s cells", src.t, src.grid.cells, grid.cells)
