"""Recorded launches (kernels/launch.py LaunchCache, GPUCAV_RECORDED_LAUNCHES) change nothing: the same steps
with the cache on and off give bitwise the same module states (CPU; on CUDA the same packed parameters reach
the same kernels, tools/gpu_campaign.sh RL).

Cases: fig21_particle_d5 at 8 um cells (3D, bubble + particle coupling, wall and far-field sides, the host step
loop) and rayleigh_collapse_compressible_3d on a 12^3 octant (three symmetry planes, the spherical radiation far
field and its memory, run by Simulation.advance: the device-clock path where the case allows it)."""
import numpy as np
import pytest

from gpucav import cases
from gpucav.device import select
from gpucav.kernels.launch import RECORDED_LAUNCHES_ENV
from gpucav.simulation import build_simulation

QUIET = {"output.samples": "2", "output.checkpoints": "0", "output.vtk_frames": "0", "output.plots": "false"}


def _states(sim) -> dict:
    out = {"t": np.array(sim.t), "steps": np.array(sim.step_count)}
    for n, m in enumerate(sim.modules):
        for k, v in m.state_dict().items():
            out[f"{n}:{type(m).__name__}:{k}"] = np.asarray(v)
    return out


def _host_steps(sim, steps):
    for _ in range(steps):
        live = sim.active()
        dt = min([sim.case.time.dt_max] + [m.max_dt(sim.t) for m in live])
        sim._step(live, dt)
        sim.t += dt
        sim.step_count += 1


def _same(a: dict, b: dict):
    assert a.keys() == b.keys()
    for k in a:
        x, y = a[k], b[k]
        assert x.dtype == y.dtype and x.shape == y.shape, k
        assert x.tobytes() == y.tobytes(), f"{k}: cache on and off differ"


DEVICES = ["cpu", pytest.param("cuda", marks=pytest.mark.gpu)]


def _run(monkeypatch, on, name, sets, params, steps=None, device="cpu"):
    monkeypatch.setenv(RECORDED_LAUNCHES_ENV, "1" if on else "0")
    sim = build_simulation(cases.build(name, {**QUIET, **sets}, params), select(device))
    fluid = next(m.solver for m in sim.modules if hasattr(getattr(m, "solver", None), "launches"))
    assert fluid.launches.enabled is on
    if steps is None:
        sim.advance()
    else:
        _host_steps(sim, steps)
    return _states(sim), fluid


@pytest.mark.parametrize("device", DEVICES)
def test_particle_case_bitwise_on_off(monkeypatch, device):
    on, sv = _run(monkeypatch, True, "fig21_particle_d5", {}, {"cell": 8e-6}, steps=4, device=device)
    off, _ = _run(monkeypatch, False, "fig21_particle_d5", {}, {"cell": 8e-6}, steps=4, device=device)
    assert len(sv.launches._sites) > 10  # the sides' fills and the stage launches went through it
    _same(on, off)


@pytest.mark.parametrize("device", DEVICES)
def test_rayleigh_3d_far_field_bitwise_on_off(monkeypatch, device):
    """Also the device clock (clock_set_dt, clock_memory_time: Simulation.advance takes it for this fluid-only
    case; on CUDA inside the CUDA graph capture of FluidSolver.advance_on_clock)."""
    ax = '{"lo":0,"hi":%g,"cells":12,"stretch":2.0}' % (8 * 50e-6)
    sets = {"fluid.axes": "[" + ",".join([ax] * 3) + "]", "time.t_end": "1.5e-7"}
    on, sv = _run(monkeypatch, True, "rayleigh_collapse_compressible_3d", sets, {}, device=device)
    off, _ = _run(monkeypatch, False, "rayleigh_collapse_compressible_3d", sets, {}, device=device)
    assert {"clock_set_dt", "clock_memory_time", ("advance_far_field", "x_hi")} <= set(sv.launches._sites)
    assert on["steps"] > 3
    _same(on, off)


@pytest.mark.parametrize("path", ["fused", "split", "split_lean", "split_x", "pencil"])
@pytest.mark.parametrize("viscous", [False, True])
def test_stage_paths_bitwise_on_off(monkeypatch, path, viscous):
    """Every stage path (2D moving gas ellipse, no-slip walls with the quadratic ghost and a sliding wall, far
    field and extrapolation sides; viscous: the split paths' viscous launches) gives the same state with the
    recorded launches on and off after 6 host-loop steps, bit for bit."""
    from dataclasses import replace

    from test_fluid_conservation import _bubble_2d
    from test_fluid_helpers import AIR, WATER_TILLOTSON

    from gpucav.fluid.options import Boundary, BoundaryConfig, SlidingWall
    from gpucav.fluid.solver import FluidSolver

    if viscous and path == "fused":
        pytest.skip("fused: no viscosity (set_path)")
    bc = BoundaryConfig(x_lo=Boundary.NO_SLIP_WALL, x_hi=Boundary.FAR_FIELD, y_lo=Boundary.NO_SLIP_WALL,
                        y_hi=Boundary.EXTRAPOLATION, no_slip_second_order=True,
                        sliding_walls=(SlidingWall("y_lo", (3.0, 0.0, 0.0)),))
    cfg = _bubble_2d(bc, n=16)
    if viscous:
        cfg = replace(cfg, viscous=True, materials=(replace(WATER_TILLOTSON, viscosity=1e-3),
                                                    replace(AIR, viscosity=1.8e-5)))
    out = {}
    for on in (True, False):
        monkeypatch.setenv(RECORDED_LAUNCHES_ENV, "1" if on else "0")
        s = FluidSolver(cfg)
        s.set_path(path)
        st, other = s.initial_state(), s.new_state()
        for _ in range(6):
            s.step(st, other, s.max_dt(0.5))
            st, other = other, st
        assert s.launches.enabled is on
        out[on] = (st.q.numpy().copy(), s.w.numpy().copy(), s.counters.numpy().copy())
    for a, b in zip(out[True], out[False]):
        assert a.tobytes() == b.tobytes()
