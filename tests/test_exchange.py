"""The fluid <-> coating wall exchange: the device path (Warp kernels on the Taichi ndarrays in place,
gpucav/exchange.py) against the modules' host NumPy path, on the CPU where both run.

* one exchange in each direction on random wall maps and random coating surface motion, for every
  geometry the coating has (planar with the wall on x >= 0 and across x = 0, r-z, 3D quarter): the
  coating's pressure table / map and the fluid's wall-velocity array agree to 1e-12 of their largest
  value.  Why not bitwise: numpy.interp evaluates slope (x - x0) + f0, the stencils (1 - t) f0 + t f1
  (and the composed planar average sums in another order): a few float64 ulps.
* the flagship case (cleaning_demo, coarse) stepped ~22 coupled steps each way: summaries within 1e-9
  relative (round-off of the exchange amplified through these nonlinear steps stays far below it; a real
  difference, e.g. a sign or a transposed map, moves the coating's numbers at the first digits).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gpucav.cases import load_module
from gpucav.device import select
from gpucav.coating.options import (Bottom, CoatingConfig, Coupling, Geometry as CoatingGeometry, LoadConfig,
                                    LoadSource, MaterialConfig as CoatingMaterial, Preset, Side)
from gpucav.config import Case, DrivingPressure, OutputConfig, TimeConfig
from gpucav.contracts import BlowUp
from gpucav.exchange import DeviceExchange, HostExchange, linear_stencil, make_exchange, profile_stencil
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  MaterialConfig, ProbeConfig, RegionState, WallPressure)
from gpucav.simulation import build_simulation

P0 = 1.0e5


def _case(kind: str) -> Case:
    """A water box over a coating: 'planar' (wall x in [0, L]), 'planar_both' (x in [-L, L]), 'rz', '3d'."""
    L, n = 60e-6, 12
    ff, sym = Boundary.FAR_FIELD, Boundary.SYMMETRY
    if kind == "3d":
        geo, cgeo = Geometry.THREE_D, CoatingGeometry.THREE_D
        axes = (AxisConfig(0.0, L, n), AxisConfig(0.0, 0.75 * L, 9), AxisConfig(0.0, L, 4))
        bnd = BoundaryConfig(x_lo=sym, x_hi=ff, y_lo=sym, y_hi=ff, z_lo=Boundary.WALL, z_hi=ff)
        side = "z_lo"
    else:
        geo = Geometry.AXISYMMETRIC if kind == "rz" else Geometry.PLANAR_2D
        cgeo = CoatingGeometry.AXISYMMETRIC if kind == "rz" else CoatingGeometry.PLANAR
        lo = -L if kind == "planar_both" else 0.0
        axes = (AxisConfig(lo, L, 2 * n if lo < 0 else n), AxisConfig(0.0, L, n))
        x_lo = Boundary.AXIS if kind == "rz" else (ff if lo < 0 else sym)
        bnd = BoundaryConfig(x_lo=x_lo, x_hi=ff, y_lo=Boundary.WALL, y_hi=ff)
        side = "y_lo"
    fluid = FluidConfig(geometry=geo, materials=(MaterialConfig(name="water"),), axes=axes, boundaries=bnd,
                        initial=InitialConfig(background=RegionState(0, P0)),
                        probes=ProbeConfig(wall_side=side, wall_pressure=WallPressure.CELL))
    coating = CoatingConfig(geometry=cgeo, thickness=10e-6, width=40e-6, cells_across=3, bottom=Bottom.BONDED,
                            side=Side.ABSORBING, material=CoatingMaterial(preset=Preset.POLYUREA),
                            load=LoadConfig(source=LoadSource.FLUID, coupling=Coupling.TWO_WAY, reference_pressure=P0))
    return Case(name="exchange_test", time=TimeConfig(t_end=1e-9, cfl=0.3),
                output=OutputConfig(samples=2, vtk_frames=0, checkpoints=0, plots=False),
                driving=DrivingPressure(p0=P0, p1=P0), fluid=fluid, coating=coating)


def _close(a, b, what):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(np.max(np.abs(a)), 1e-300)
    err = np.max(np.abs(a - b)) / scale
    assert err < 1e-12, f"{what}: device path differs from the host path by {err:.2e} of max |value|"


def test_linear_stencil_is_numpy_interp():
    """The stencil builder reproduces numpy.interp, ends held (the host path's interpolation)."""
    rng = np.random.default_rng(3)
    xp = np.sort(rng.uniform(-1, 2, 17))
    fp = rng.normal(size=17)
    x = np.concatenate([rng.uniform(-2, 3, 50), xp, [xp[0], xp[-1]]])
    i, w = linear_stencil(xp, x)
    assert np.allclose((fp[i] * w).sum(axis=1), np.interp(x, xp, fp), rtol=0, atol=1e-14)
    # the planar wall across x = 0: mirrored average, then the table radii (host: two np.interp)
    r = np.linspace(-1, 1, 20) + 0.01 * rng.normal(size=20)
    p = rng.normal(size=20)
    rt = np.linspace(0, 1.3, 40)
    order = np.argsort(r)
    rr = np.unique(np.abs(r))
    prof = 0.5 * (np.interp(rr, r[order], p[order]) + np.interp(-rr, r[order], p[order]))
    i, w = profile_stencil(r, rt)
    assert np.allclose((p[i] * w).sum(axis=1), np.interp(rt, rr, prof), rtol=0, atol=1e-14)


#: the CPU in CI; CUDA (pytest -m gpu) checks the same on the GPU, where the device path is the default
DEVICES = [pytest.param("cpu", id="cpu"), pytest.param("cuda", id="cuda", marks=pytest.mark.gpu)]


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("kind", ["planar", "planar_both", "rz", "3d"])
def test_one_exchange_device_equals_host(kind, device):
    sim = build_simulation(_case(kind), select(device), exchange="host")
    fluid, coating = sim.fluid, sim.coating
    mpm = coating.mpm
    rng = np.random.default_rng(7)
    p = fluid.wall.p
    p.assign(P0 + 1e6 * rng.uniform(0.0, 1.0, size=p.shape))
    # surface motion: random velocities, top samples shifted along the layer by < a quarter spacing
    x = mpm.x.to_numpy()
    x[:, 0] += 0.25 * mpm.hp * rng.uniform(-1.0, 1.0, size=len(x))
    mpm.x.from_numpy(x)
    mpm.v.from_numpy(rng.normal(size=mpm.v.shape + (mpm.dim,)))
    table = mpm.pmap if mpm.dim == 3 else mpm.ptab
    wall_v = fluid.solver.boundaries.wall_v[fluid.wall.side]

    host = HostExchange()
    host.to_coating(fluid, coating)
    host.to_fluid(coating, fluid)
    t_host, v_host = table.to_numpy().copy(), wall_v.numpy().copy()
    assert np.max(np.abs(v_host)) > 0.1 and np.max(np.abs(t_host)) > 1e5  # the check sees real data

    table.from_numpy(np.zeros_like(t_host))
    wall_v.zero_()
    dev = DeviceExchange(fluid, coating)
    dev.to_coating(fluid, coating)
    dev.to_fluid(coating, fluid)
    _close(table.to_numpy(), t_host, f"{kind}: coating pressure table")
    _close(wall_v.numpy(), v_host, f"{kind}: fluid wall velocity")
    assert mpm.fluid_load and mpm.pscale == 1.0
    p_centre = coating._p_centre  # the host path's series value
    coating._p_centre = 0.0
    dev.before_sample(fluid, coating)
    assert abs(coating._p_centre - p_centre) <= 1e-12 * abs(p_centre)


def test_a_blown_up_coating_stops_as_a_blowup(cpu_device):
    """A coating whose surface velocity went non-finite stops the run as a coating BlowUp (the runner then
    writes checkpoints/blowup.h5), not as the fluid's 'wall velocity' input error."""
    sim = build_simulation(_case("rz"), cpu_device, exchange="host")
    mpm = sim.coating.mpm
    v = mpm.v.to_numpy()
    v[:] = np.nan
    mpm.v.from_numpy(v)
    host = HostExchange()
    host.to_coating(sim.fluid, sim.coating)
    with pytest.raises(BlowUp, match="coating: non-finite surface velocity") as e:
        host.to_fluid(sim.coating, sim.fluid, 1.5e-9)
    assert e.value.t == 1.5e-9


def test_auto_mode_is_host_on_cpu(cpu_device):
    """'auto' keeps the CPU on the host path (the CPU goldens were made with it); 'device' forces Warp."""
    sim = build_simulation(_case("planar"), cpu_device, exchange="auto")
    assert isinstance(sim.exchange, HostExchange)
    assert isinstance(make_exchange("device", sim.fluid, sim.coating), DeviceExchange)
    with pytest.raises(ValueError, match="exchange: mode"):
        make_exchange("gpu", sim.fluid, sim.coating)


@pytest.mark.gpu
def test_auto_mode_is_device_on_cuda():
    """On CUDA the loop keeps the wall exchange on the device unless told otherwise."""
    sim = build_simulation(_case("rz"), select("cuda"), exchange="auto")
    assert isinstance(sim.exchange, DeviceExchange)


@pytest.mark.parametrize("device", DEVICES)
def test_cleaning_demo_steps_same_both_paths(device):
    """The flagship case, coarse (7 um cells, ~22 coupled steps): host and device exchange give one answer.
    On CUDA the MPM scatter's float64 atomics add in a varying order (gpucav/verification/golden.py), so
    two runs differ from the first step at round-off even on one path: there the bar is the GPU coating
    parity suite's float64 1e-8 (tests/test_gpu_parity_coating.py)."""
    rel = 1e-9 if device == "cpu" else 1e-8
    demo = load_module("cleaning_demo")
    case = demo.make_case(cell=7e-6, domain=70e-6)
    case = dataclasses.replace(case, time=dataclasses.replace(case.time, t_end=4e-8),
                               output=OutputConfig(samples=3, vtk_frames=0, checkpoints=0, plots=False))
    out = {}
    for mode in ("host", "device"):
        sim = build_simulation(case, select(device), exchange=mode)
        assert sim.exchange.mode == mode
        sim.advance()
        f = sim.coating.mpm.fields()
        out[mode] = (sim.summary(), f["x"] - f["x0"], sim.step_count)
    (sh, uh, nh), (sd, ud, nd) = out["host"], out["device"]
    assert nh == nd >= 15
    moved = np.max(np.abs(uh))
    assert moved > 0.0  # the coating was loaded and moved
    np.testing.assert_allclose(ud, uh, rtol=0, atol=rel * moved)
    for k, (v, _u) in sh.items():
        if v is not None and np.isfinite(v):
            assert sd[k][0] == pytest.approx(v, rel=rel, abs=1e-30), k
