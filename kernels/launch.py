"""Launch shapes shared by the kernel packages (no kernels here)."""

import os
import struct

import numpy as np
import warp as wp

REDUCE_BLOCK = 256  # threads per block of the block-reduced maxima (Warp's default block_dim: no extra build)


def reduce_launch(shape, device) -> tuple[tuple[int, int], int | None, list[int]]:
    """(launch dim, block_dim, [ni, nj, ncell]) of a block-reduced kernel over cells of ``shape`` (nk, nj, ni), i
    fastest: blocks of REDUCE_BLOCK threads on CUDA; on the CPU, where Warp's tiles are one thread wide, blocks of
    one and block_dim None (the module's default: no second CPU build).  Used by the fluid's max_signal_rate /
    max_viscous_rate."""
    nk, nj, ni = shape
    ncell = nk * nj * ni
    if wp.get_device(device).is_cuda:
        return ((ncell + REDUCE_BLOCK - 1) // REDUCE_BLOCK, REDUCE_BLOCK), REDUCE_BLOCK, [ni, nj, ncell]
    return (ncell, 1), None, [ni, nj, ncell]


RECORDED_LAUNCHES_ENV = "GPUCAV_RECORDED_LAUNCHES"  # "0": every LaunchCache launches through plain wp.launch


def recorded_launches_enabled() -> bool:
    """Whether a new LaunchCache records its launches (environment GPUCAV_RECORDED_LAUNCHES, default on; "0",
    "off", "false" or "no" turns it off, for A/B timing)."""
    return os.environ.get(RECORDED_LAUNCHES_ENV, "1").strip().lower() not in ("0", "off", "false", "no")


def arg_key(v):
    """What decides how kernel argument ``v`` packs: an array by its identity (the caller keeps the object),
    a scalar by its type and exact bits (so -0.0 differs from 0.0 and a NaN equals only its own bit pattern),
    a Warp scalar (wp.float64(x)) by its type and value's bits; anything else (vectors, structs, which may change
    in place) gets a key equal to nothing, i.e. it is always re-packed."""
    t = type(v)
    if t is float:
        return t, _F64.pack(v)
    if t is int or t is bool:
        return t, v
    if wp.types.is_array(v):
        return "array", id(v)
    if isinstance(v, np.generic):
        return v.dtype.str, v.tobytes()
    if hasattr(v, "value") and wp.types.is_scalar(v):
        x = v.value
        return t, type(x), _F64.pack(x) if isinstance(x, float) else x
    return object()


_F64 = struct.Struct("<d")
_BY_IDENTITY = frozenset((float, int, bool, wp.array))  # the same object packs the same (arrays: the same pointer)


class LaunchCache:
    """Recorded kernel launches of fixed call sites, replayed with only the changed arguments re-packed.

    ``wp.launch`` converts every argument to its C type on every call (~1 us an argument on the host);
    ``launch(site, kernel, dim, inputs, outputs, device)`` records the launch the first time a ``site`` (any
    hashable key naming one call site) is seen (``wp.launch(..., record_cmd=True)``), keeps the arguments, and
    afterwards re-packs only those whose ``arg_key`` changed (arrays by identity, scalars by type and bits), sets
    the new launch dimensions when they change, and replays the recorded ``wp.Launch`` (the parameters wp.launch
    would pack, hence the same kernel run; a replay inside a CUDA graph capture is captured like a wp.launch
    and retains the module).  A different kernel, device, block_dim or argument count at a site records it
    again.  ``enabled=False`` (or GPUCAV_RECORDED_LAUNCHES=0 when ``enabled`` is None) makes every call a plain
    wp.launch.
    """

    def __init__(self, enabled: bool | None = None):
        self.enabled = recorded_launches_enabled() if enabled is None else bool(enabled)
        self._sites: dict = {}

    def launch(self, site, kernel, dim, inputs=(), outputs=(), device=None, block_dim=None) -> None:
        """Launch ``kernel`` like ``wp.launch(kernel, dim=dim, inputs=inputs, outputs=outputs, device=device,
        block_dim=block_dim)`` through the recording of ``site``."""
        extra = {} if block_dim is None else {"block_dim": block_dim}
        if not self.enabled or kernel.is_generic:
            wp.launch(kernel, dim=dim, inputs=inputs, outputs=outputs, device=device, **extra)
            return
        args = [*inputs, *outputs]
        rec = self._sites.get(site)
        if rec is None or rec[0] is not kernel or rec[1] != device or rec[2] != block_dim or len(rec[4]) != len(args):
            cmd = wp.launch(kernel, dim=dim, inputs=list(inputs), outputs=list(outputs), device=device,
                            record_cmd=True, **extra)
            if cmd is None:  # Warp records nothing for an empty launch (dim 0), which runs nothing: as wp.launch
                return
            self._sites[site] = [kernel, device, block_dim, dim, [arg_key(v) for v in args], args, cmd]
            cmd.launch()
            return
        keys, refs, cmd = rec[4], rec[5], rec[6]
        for i, v in enumerate(args):
            r = refs[i]
            if v is r and type(v) in _BY_IDENTITY:  # the held object itself, and one that cannot change in place
                continue
            key = arg_key(v)
            if key != keys[i]:
                cmd.set_param_at_index(i, v)
                keys[i] = key
            refs[i] = v  # held, so that an array's id stays its own
        if dim != rec[3]:
            cmd.set_dim(dim)
            rec[3] = dim
        cmd.launch()
