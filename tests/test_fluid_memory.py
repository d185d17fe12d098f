"""Bytes per cell of the live fluid solver (gpucav/fluid/memory.py) and the lean split path (one face-flux array).

Tolerances: the byte counts are exact integers; the lean path must equal the split path bit for bit (it sums the
same terms in the same order, only through memory).
"""
from dataclasses import replace

import numpy as np
import pytest

from test_fluid_conservation import PERIODIC, _bubble_2d
from test_fluid_helpers import AIR, WATER_TILLOTSON
from gpucav.fluid import bench
from gpucav.fluid.memory import largest_cube, memory_table
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, Ellipsoid, FluidConfig, Geometry,
                                  InitialConfig, RegionState, TimeScheme)
from gpucav.fluid.solver import FluidSolver


def _cube(n=4):
    return FluidConfig(geometry=Geometry.THREE_D, axes=(AxisConfig(-1e-3, 1e-3, n),) * 3,
                       materials=(WATER_TILLOTSON, AIR), thinc=True,
                       initial=InitialConfig(background=RegionState(0, 1e5, None, (50.0, 0.0, -20.0)),
                                             bubbles=(Ellipsoid((0, 0, 0), (0.5e-3,) * 3,
                                                                RegionState(1, 2e6, 20.0, (0, 0, 0)), smoothing=1.0),)))


def _run(sv, steps=3):
    st, other = sv.initial_state(), sv.new_state()
    for _ in range(steps):
        sv.step(st, other, sv.max_dt(0.4))
        st, other = other, st
    return st, other


@pytest.mark.parametrize("path", ["split", "split_lean", "split_x", "pencil", "fused"])
def test_memory_table_lists_the_live_arrays(path):
    """3D, two materials (nvar 10, nprim 8), float64, after three steps: the grid arrays found on the live solver
    are the two states, the primitives and the path's face-flux arrays (split: one per axis; lean: one plus the
    summed right-hand side; x-flux: one; fused: none) -- no RK stage arrays -- and the bytes per padded cell are
    their sum (float64: 8 bytes a value).  In float32 that is 244 / 196 / 156 / 112 bytes (the issue's goal:
    <= 200; 768^3 in 80 GB needs <= 173.9 per padded cell)."""
    sv = FluidSolver(_cube())
    sv.set_path(path)
    assert sv.path == path
    st, other = _run(sv)
    t = memory_table(sv, [st, other])
    grid = sorted((r["name"], tuple(r["shape"][:1])) for r in t["rows"] if r["grid"])
    fluxes = {"split": [("_fluxes[0]", (11,)), ("_fluxes[1]", (11,)), ("_fluxes[2]", (11,))],
              "split_lean": [("_acc", (10,)), ("_fluxes[0]", (11,))], "split_x": [("_fluxes[0]", (11,))],
              "pencil": [("_fluxes[0]", (11,))], "fused": []}[path]
    assert grid == sorted([("state[0].q", (10,)), ("state[1].q", (10,)), ("w", (8,))] + fluxes)
    values = {"split": 2 * 10 + 8 + 3 * 11, "split_lean": 3 * 10 + 8 + 11, "split_x": 2 * 10 + 8 + 11,
              "pencil": 2 * 10 + 8 + 11, "fused": 2 * 10 + 8}[path]
    assert t["grid_values_per_cell"] == values and t["bytes_per_cell"] == 8 * values
    padded = int(np.prod(sv.grid.array_shape))
    assert t["grid_bytes"] == sum(r["bytes"] for r in t["rows"] if r["grid"]) == 8 * values * padded
    assert 4 * values == {"split": 244, "split_lean": 196, "split_x": 156, "pencil": 156, "fused": 112}[path]
    assert sv.values_per_cell() == values  # the model the CUDA path choice uses
    assert (largest_cube(4.0 * values, 80e9) >= 768) == (path in ("split_x", "pencil", "fused"))


def test_largest_cube_is_the_largest_that_fits():
    for b, mem in ((196.0, 80e9), (244.0, 80e9), (112.0, 80e9), (392.0, 1e6)):
        n = largest_cube(b, mem, 2)
        assert (n + 4) ** 3 * b <= mem < (n + 5) ** 3 * b
    assert largest_cube(196.0, 80e9) == 737 and largest_cube(244.0, 80e9) == 685


@pytest.mark.parametrize("name", ["rz_viscous", "planar_rk3", "cube"])
def test_one_buffer_paths_equal_split_bitwise(name):
    """The one-buffer split paths (lean: summed right-hand side; x-flux: y and z faces evaluated in the update;
    pencil: the last axis swept in segments of 4 cells, a short last segment included) give the split path's
    states and primitives exactly: r-z (hoop term) with viscosity (extra right-hand side), planar periodic with
    SSP-RK3, and 3D with THINC."""
    rz = BoundaryConfig(x_lo=Boundary.AXIS, x_hi=Boundary.WALL, y_lo=Boundary.WALL, y_hi=Boundary.FAR_FIELD)
    cfg = {"rz_viscous": replace(_bubble_2d(rz, Geometry.AXISYMMETRIC, velocity=(0.0, 0.0), n=10), viscous=True,
                                 materials=(replace(WATER_TILLOTSON, viscosity=50.0), replace(AIR, viscosity=1.0))),
           "planar_rk3": replace(_bubble_2d(PERIODIC, n=10), time_scheme=TimeScheme.SSP_RK3),
           "cube": _cube(6)}[name]
    out = []
    for path in ("split", "split_lean", "split_x", "pencil"):
        sv = FluidSolver(cfg)
        sv.set_path(path)
        sv.pencil_segment = 4
        st, other = _run(sv, 4)
        out.append((st.q.numpy(), sv.w.numpy(), sv.path))
        assert memory_table(sv, [st, other])["grid_values_per_cell"] == sv.values_per_cell()
    assert [o[2] for o in out] == ["split", "split_lean", "split_x", "pencil"]
    for o in out[1:]:
        assert np.array_equal(out[0][0], o[0]) and np.array_equal(out[0][1], o[1])


def test_bench_fluid_cpu_smoke():
    """gpucav bench fluid at 4^3 (one precision, every path) and 8^2 r-z: every timing and the table are there;
    bytes per cell 488 / 392 / 312 / 312 / 224 in float64; before issue 18 the two RK stage arrays added 160."""
    r = bench.run_bench("cpu", n=4, steps=1, precisions="float64", graph_steps=2, rz=8, rz_steps=2)
    by = {x["path"]: x for x in r["results"]}
    assert {p: by[p]["bytes_per_cell"] for p in by} == {"split": 488.0, "split_lean": 392.0, "split_x": 312.0,
                                                         "pencil": 312.0, "fused": 224.0}
    assert by["split"]["bytes_per_cell_before_issue18"] == 648.0 and "bytes_per_cell_before_issue18" not in by["split_lean"]
    for x in r["results"]:
        assert x["step_s"] > 0 and x["clock_step_s"] > 0 and x["largest_cubic_grid_80GB"] > 500
    assert r["rz"][0]["host_clock_steps_per_s"] > 0 and r["rz"][0]["device_clock_steps_per_s"] > 0
