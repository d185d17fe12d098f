"""The fluid <-> coating wall exchange of the coupling loop: through the host, or on the device.

Each coupled step hands the fluid's wall-pressure map to the coating (top traction) and, two-way, the
coating's top-surface normal velocity back to the fluid's wall (moving-wall ghost condition).  Two
interchangeable paths do it, chosen once when the loop is built:

* :class:`HostExchange` -- the modules' own NumPy path: ``fluid.wall_pressure()`` copies the map to the
  host, ``coating.apply_wall_pressure`` interpolates it into the coating's table, and
  ``coating.surface_velocity()`` / ``fluid.set_wall_velocity`` bring the velocity back the same way.
  One device-to-host and one host-to-device copy per direction and step.
* :class:`DeviceExchange` -- the same interpolations as Warp kernels (``gpucav.kernels.coupling``) that
  read the fluid's Warp arrays and the coating's Taichi ndarrays in place: Warp sees a Taichi ndarray
  through its data pointer (Taichi's LLVM backends, CPU and CUDA, allocate ndarrays as plain memory, and
  Taichi runs in the primary CUDA context of device 0, as Warp does for ``cuda:0``).  No host copy per
  step.  Ordering on CUDA: Taichi launches on the legacy default stream and Warp's streams are created
  blocking (CU_STREAM_DEFAULT), so each library's kernels wait for the other's earlier work without an
  explicit synchronisation.  Stencils over points that do not move (wall cell centres, the coating's
  table radii and 3D lattice) are built once on the host; the 2D surface velocity bisects the top
  samples' current positions on the device.

Both paths give the same numbers to round-off (tests/test_exchange.py compares them on the CPU, where
the device path runs just as well).  ``mode``: 'host', 'device', or 'auto' = device on CUDA, host on
the CPU (the CPU goldens were made with the host path).  The environment variable ``GPUCAV_EXCHANGE``
overrides the case's default (``build_simulation``).

The device path leaves two host-side records to sampling time: the coating's ``p_centre`` series value
(read from the table's r = 0 entry) and, in 2D, a check that the top samples are still ordered along
the layer (the bisection assumes it; if a run ever folds the surface it falls back to the host path
with a warning).
"""
from __future__ import annotations

import logging
import math

import numpy as np
import warp as wp
from taichi.lang import impl as ti_impl

import gpucav.kernels.coating.mpm as CK

from .contracts import BlowUp
from .kernels.coupling import exchange_kernels_for

log = logging.getLogger(__name__)

MODES = ("auto", "host", "device")
_GEOMETRY = {"2d_axisymmetric": "axisymmetric", "2d_planar": "planar", "3d": "3d"}


class ExchangeError(RuntimeError):
    """The device path cannot serve this pair of modules (the loop then uses the host path)."""


# ---------------------------------------------------------------------------------------------- stencils
def linear_stencil(xp: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices and weights (each (len(x), 2)) of numpy.interp(x, xp, .) for increasing ``xp``: the two
    bracketing points, end values held outside [xp[0], xp[-1]]."""
    xp, x = np.asarray(xp, float), np.asarray(x, float)
    n = len(xp)
    if n == 1:
        return np.zeros((len(x), 2), np.int64), np.tile([1.0, 0.0], (len(x), 1))
    j = np.clip(np.searchsorted(xp, x, side="right") - 1, 0, n - 2)
    t = np.clip((x - xp[j]) / (xp[j + 1] - xp[j]), 0.0, 1.0)
    return np.stack([j, j + 1], axis=1), np.stack([1.0 - t, t], axis=1)


def compose(outer: tuple[np.ndarray, np.ndarray], inner: tuple[np.ndarray, np.ndarray]):
    """Stencil of applying ``inner`` (rows over the source) then ``outer`` (rows over inner's rows)."""
    oi, ow = outer
    ii, iw = inner
    idx = ii[oi].reshape(len(oi), -1)
    wts = (ow[:, :, None] * iw[oi]).reshape(len(oi), -1)
    return idx, wts


def profile_stencil(coords: np.ndarray, rt: np.ndarray):
    """Stencil from the 2D wall map (cell order) to the coating's table radii ``rt``, as the coating's host
    path does it: sort by coordinate; a wall spanning both sides of x = 0 is averaged over +-|x|."""
    r = np.asarray(coords, float)
    order = np.argsort(r)
    rs = r[order]
    if rs[0] < 0.0:
        rr = np.unique(np.abs(rs))
        pi, pw = linear_stencil(rs, rr)
        mi, mw = linear_stencil(rs, -rr)
        inner = (np.concatenate([pi, mi], axis=1), 0.5 * np.concatenate([pw, mw], axis=1))
    else:
        rr = rs
        inner = (np.arange(len(rs))[:, None], np.ones((len(rs), 1)))
    idx, wts = compose(linear_stencil(rr, rt), inner)
    return order[idx], wts


def map_axis_stencil(xc: np.ndarray, g: np.ndarray):
    """One axis of the 3D map stencil: the coating's quarter sees the wall at |x|, averaged over the
    quadrants the fluid wall covers, nearest edge value outside (as CoatingMPM.set_pressure_map)."""
    xc = np.asarray(xc, float)
    lo, hi = xc.min(), xc.max()
    gc = np.clip(g, lo, hi)
    parts = [linear_stencil(xc, np.clip(s * gc, lo, hi)) for s in (1.0, -1.0) if not (s < 0 and lo >= 0)]
    idx = np.concatenate([p[0] for p in parts], axis=1)
    wts = np.concatenate([p[1] for p in parts], axis=1) / len(parts)
    return idx, wts


# ---------------------------------------------------------------------------------------------- paths
class HostExchange:
    """The modules' NumPy path (one host round trip per direction and step)."""

    mode = "host"

    def to_coating(self, fluid, coating) -> None:
        coating.apply_wall_pressure(fluid.wall_pressure())

    def to_fluid(self, coating, fluid, t: float = math.nan) -> None:
        v = coating.surface_velocity()
        if v is not None and not np.all(np.isfinite(v)):  # the MPM blew up in this step: stop with a checkpoint
            raise BlowUp("coating", int(coating.mpm.substeps), t, "top surface", "non-finite surface velocity")
        fluid.set_wall_velocity(v)

    def before_sample(self, fluid, coating) -> "HostExchange":
        return self


def taichi_as_warp(nd, dtype, shape: tuple[int, ...], device: str):
    """A Warp array over the memory of Taichi ndarray ``nd`` (no copy, no ownership: keep ``nd`` alive)."""
    try:
        ptr = int(ti_impl.get_runtime().prog.get_ndarray_data_ptr_as_int(nd.arr))
    except AttributeError as e:  # a Taichi without this entry point: the host path is used
        raise ExchangeError(f"Taichi does not expose ndarray data pointers ({e})") from e
    if ptr == 0:
        raise ExchangeError("Taichi returned a null ndarray data pointer (backend without plain allocations)")
    return wp.array(ptr=ptr, dtype=dtype, shape=shape, device=device)


class DeviceExchange:
    """The exchange as Warp kernels on the arrays where the data live (see the module docstring)."""

    mode = "device"

    def __init__(self, fluid, coating):
        sv = fluid.solver
        wall = fluid.wall
        if wall is None:
            raise ValueError("fluid: no wall side (set probes.wall_side or a 'wall' boundary)")
        self.real, self.device = sv.real, sv.device
        self.k = exchange_kernels_for(sv.real)
        mpm, cfg = coating.mpm, coating.cfg
        if (mpm.np_fp == np.float64) != (sv.real is wp.float64):
            raise ExchangeError("the fluid and the coating use different float types")
        arch = ti_impl.current_cfg().arch.name
        if wp.get_device(self.device).is_cuda != (arch == "cuda") or (wp.get_device(self.device).is_cuda
                                                                     and wp.get_device(self.device).ordinal != 0):
            raise ExchangeError(f"Warp runs on {self.device} and Taichi on {arch} (device 0): not one device")
        geo = _GEOMETRY.get(fluid.cfg.geometry.value, "planar")
        self.apply = cfg.load.source.value == "fluid"
        self.two_way = cfg.load.coupling.value == "two_way"
        if self.apply and geo != cfg.geometry.value:
            raise ValueError(f"coating: wall load geometry '{geo}' does not match the coating's "
                             f"'{cfg.geometry.value}'")
        self.side = wall.side
        axis, hi = divmod(["x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"].index(self.side), 2)
        kind = next(k for _a, _s, name, k, _c in sv.boundaries.sides if name == self.side)
        if self.two_way and kind.value not in ("wall", "no_slip_wall"):
            raise ValueError(f"wall velocity on {self.side}: the side is '{kind.value}', only a wall can move")
        self.sign = -1.0 if hi else 1.0
        self.p_ref = float(cfg.load.reference_pressure)
        self.dim3 = mpm.dim == 3
        self.mpm, self.coating = mpm, coating
        self.applied = False  # no map handed over yet: the coating's table still holds its initial shape
        fp = sv.real
        to_dev = lambda a, dt: wp.array(np.ascontiguousarray(a, dtype=dt), dtype=wp.int32 if dt == np.int32
                                        else wp.float64, device=self.device)
        coords = tuple(np.asarray(c, float) for c in wall.coords)
        self.top = taichi_as_warp(mpm.top_out, fp, (len(mpm.top_idx), 4), self.device)
        if self.dim3:
            g = np.arange(mpm.nmap) * mpm.tab_dr
            self.pmap = taichi_as_warp(mpm.pmap, fp, (mpm.nmap, mpm.nmap), self.device)
            (ix, wx), (iy, wy) = map_axis_stencil(coords[0], g), map_axis_stencil(coords[1], g)
            self.p_st = [to_dev(ix, np.int32), to_dev(wx, float), to_dev(iy, np.int32), to_dev(wy, float)]
            ux, uy = np.unique(mpm.top_xy0[:, 0]), np.unique(mpm.top_xy0[:, 1])
            node = np.zeros((len(ux), len(uy)), np.int32)
            node[np.searchsorted(ux, mpm.top_xy0[:, 0]), np.searchsorted(uy, mpm.top_xy0[:, 1])] = \
                np.arange(len(mpm.top_xy0))
            vx = linear_stencil(ux, np.clip(np.abs(coords[0]), ux[0], ux[-1]))
            vy = linear_stencil(uy, np.clip(np.abs(coords[1]), uy[0], uy[-1]))
            self.v_st = [to_dev(node, np.int32), to_dev(vx[0], np.int32), to_dev(vx[1], float),
                         to_dev(vy[0], np.int32), to_dev(vy[1], float)]
            self.shape = (len(coords[1]), len(coords[0]))  # the fluid's (n_y, n_x) storage
            self.host_coords = coords
        else:
            self.ptab = taichi_as_warp(mpm.ptab, fp, (mpm.ntab,), self.device)
            rt = np.arange(mpm.ntab) * mpm.tab_dr
            idx, wts = profile_stencil(coords[0], rt)
            self.p_st = [to_dev(idx, np.int32), to_dev(wts, float)]
            self.xq = to_dev(np.abs(coords[0]), float)
            self.n_wall = len(coords[0])
            self.bad = wp.zeros(1, dtype=wp.int32, device=self.device)
            self.host_coords = coords[0]
        if self.apply:
            # what the host path's first apply_wall_pressure would leave: the coating samples its surface
            # velocity on these coords and saves them in checkpoints
            coating._coords = self.host_coords
            if self.dim3:
                mpm._set_map_flag(True)

    def to_coating(self, fluid, coating) -> None:
        if not self.apply:
            return  # the case asked for the synthetic pulse: the fluid's map is not applied
        k, p = self.k, fluid.wall.p  # looked up every step: the fluid makes new maps at a BEM hand-off
        if self.dim3:
            wp.launch(k.resample_map, dim=(self.mpm.nmap, self.mpm.nmap), device=self.device,
                      inputs=[p, *self.p_st, self.p_ref], outputs=[self.pmap])
        else:
            wp.launch(k.resample_profile, dim=self.mpm.ntab, device=self.device,
                      inputs=[p, *self.p_st, self.p_ref], outputs=[self.ptab])
        self.mpm.pscale, self.mpm.fluid_load = 1.0, True
        self.applied = True

    def to_fluid(self, coating, fluid, t: float = math.nan) -> None:
        """(A non-finite coating velocity is not checked here: CoatingMPM.advance raises before it returns.)"""
        if not (self.two_way and self.apply):
            return  # one-way: the wall stays rigid (its velocity array stays zero)
        mpm = self.mpm
        CK.gather(mpm.top_dev, mpm.x, mpm.v, mpm.top_out, mpm.dim)
        out = fluid.solver.boundaries.wall_v[self.side]
        if self.dim3:
            wp.launch(self.k.surface_velocity_map, dim=self.shape, device=self.device,
                      inputs=[self.top, *self.v_st, self.sign], outputs=[out])
        else:
            wp.launch(self.k.surface_velocity_profile, dim=self.n_wall, device=self.device,
                      inputs=[self.top, self.xq, self.sign], outputs=[out])

    def before_sample(self, fluid, coating):
        """Host-side records at an output sample; returns the exchange to use from now on."""
        if not self.applied:
            return self
        mpm = self.mpm
        coating._p_centre = float(mpm.pmap.to_numpy()[0, 0] if self.dim3 else mpm.ptab.to_numpy()[0])
        if not self.dim3 and self.two_way and self.top.shape[0] > 1:
            self.bad.zero_()
            CK.gather(mpm.top_dev, mpm.x, mpm.v, mpm.top_out, mpm.dim)
            wp.launch(self.k.count_unsorted, dim=self.top.shape[0] - 1, device=self.device,
                      inputs=[self.top], outputs=[self.bad])
            if int(self.bad.numpy()[0]):
                log.warning("exchange: the coating's top samples are no longer ordered along the layer "
                            "(folded surface); using the host path from here on")
                return HostExchange()
        return self


def make_exchange(mode: str, fluid, coating):
    """The exchange for this fluid and coating: ``mode`` 'host', 'device' or 'auto' (device on CUDA)."""
    if mode not in MODES:
        raise ValueError(f"exchange: mode must be one of {', '.join(MODES)}, got {mode!r}")
    if fluid is None or coating is None or mode == "host":
        return HostExchange()
    if mode == "auto" and not wp.get_device(fluid.solver.device).is_cuda:
        return HostExchange()
    try:
        ex = DeviceExchange(fluid, coating)
        log.info("exchange: fluid <-> coating wall data stay on %s (Warp kernels on the Taichi arrays)", ex.device)
        return ex
    except ExchangeError as e:
        if mode == "device":
            raise
        log.warning("exchange: device path unavailable (%s); the wall exchange goes through the host", e)
        return HostExchange()


__all__ = ["MODES", "HostExchange", "DeviceExchange", "ExchangeError", "make_exchange", "linear_stencil",
           "profile_stencil", "map_axis_stencil", "taichi_as_warp"]
