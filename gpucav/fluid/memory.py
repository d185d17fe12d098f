"""Device memory of a live FluidSolver: every Warp array it holds, its bytes per cell, the largest cube.

``memory_table(solver, states)`` walks the solver, its boundaries and the given states (FluidState or
Warp arrays) for Warp arrays (attributes, and lists / tuples / dicts of them), so the table is what the
run allocated, not a hand count: lazily allocated arrays (the split path's face fluxes, the extra
right-hand side) appear once a step has used them.  An array whose trailing three extents are the
padded grid's is a grid array: its bytes per cell are its bytes over the padded cell count; the rest
(material table, face coordinates, wall maps, clock) scale with n or n^2 and are listed as a total.
"""
from __future__ import annotations

import math

import numpy as np
import warp as wp


def _arrays(obj, prefix: str, seen: set, out: list) -> None:
    if isinstance(obj, wp.array):
        if id(obj) not in seen:
            seen.add(id(obj))
            out.append((prefix, obj))
        return
    if isinstance(obj, (list, tuple)):
        for i, x in enumerate(obj):
            _arrays(x, f"{prefix}[{i}]", seen, out)
    elif isinstance(obj, dict):
        for k, x in obj.items():
            _arrays(x, f"{prefix}[{k}]", seen, out)


def memory_table(solver, states=()) -> dict:
    """Rows (name, shape, dtype, bytes, grid, bytes_per_cell) of every Warp array of ``solver`` (and its
    ``boundaries``, and ``states``: FluidState objects or arrays), the grid arrays' bytes per padded cell
    (``bytes_per_cell``) and per interior cell, the total bytes and the values per cell."""
    seen: set = set()
    found: list = []
    for i, st in enumerate(states):
        _arrays(getattr(st, "q", st), f"state[{i}].q", seen, found)
    for name, val in vars(solver).items():
        _arrays(val, name, seen, found)
    for name, val in vars(solver.boundaries).items():
        _arrays(val, f"boundaries.{name}", seen, found)
    shape = tuple(solver.grid.array_shape)
    padded = int(np.prod(shape))
    rows, grid_bytes, other_bytes, values = [], 0, 0, 0
    for name, a in found:
        nbytes = int(a.size) * int(wp.types.type_size_in_bytes(a.dtype))
        grid = tuple(a.shape[-3:]) == shape and a.ndim >= 3
        per = nbytes / padded if grid else 0.0
        if grid:
            grid_bytes += nbytes
            values += int(a.size) // padded
        else:
            other_bytes += nbytes
        rows.append({"name": name, "shape": list(a.shape), "dtype": str(a.dtype.__name__), "bytes": nbytes,
                     "grid": grid, "bytes_per_cell": per})
    rows.sort(key=lambda r: (-r["bytes"], r["name"]))
    cells = solver.grid.cell_count
    return {"rows": rows, "bytes_per_cell": grid_bytes / padded, "bytes_per_interior_cell": grid_bytes / cells,
            "grid_values_per_cell": values, "grid_bytes": grid_bytes, "other_bytes": other_bytes,
            "total_bytes": grid_bytes + other_bytes}


def largest_cube(bytes_per_cell: float, memory_bytes: float, halo: int = 2) -> int:
    """The largest n with (n + 2 halo)^3 padded cells x bytes_per_cell <= memory_bytes (3D)."""
    if bytes_per_cell <= 0:
        return 0
    n = int(math.floor((memory_bytes / bytes_per_cell) ** (1.0 / 3.0))) - 2 * halo
    while n > 0 and (n + 2 * halo) ** 3 * bytes_per_cell > memory_bytes:
        n -= 1
    while (n + 1 + 2 * halo) ** 3 * bytes_per_cell <= memory_bytes:
        n += 1
    return max(n, 0)


def format_table(table: dict) -> str:
    """The table as text lines (grid arrays first), for logs and the benchmark printout."""
    lines = [f"{'array':<28} {'shape':<26} {'dtype':<8} {'MB':>10} {'B/cell':>8}"]
    for r in table["rows"]:
        lines.append(f"{r['name']:<28} {str(tuple(r['shape'])):<26} {r['dtype']:<8} {r['bytes'] / 1e6:>10.3f} "
                     f"{r['bytes_per_cell']:>8.1f}")
    lines.append(f"grid arrays: {table['bytes_per_cell']:.1f} B per padded cell ({table['grid_values_per_cell']} values), "
                 f"{table['bytes_per_interior_cell']:.1f} B per interior cell; others {table['other_bytes'] / 1e6:.3f} MB")
    return "\n".join(lines)


__all__ = ["format_table", "largest_cube", "memory_table"]
