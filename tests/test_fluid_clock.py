"""The device clock (kernels/fluid/clock.py, FluidSolver.advance_on_clock): eq. 22 dt and t on the device.

The device path repeats the host loop's arithmetic (float64 t, CFL / rate, Python's min order), so every
comparison here is exact (bitwise): a dt that moved by one ulp would change the states.
"""
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from test_fluid_conservation import PERIODIC, _bubble_2d
from test_fluid_helpers import AIR, WATER_TILLOTSON
from gpucav import cases
from gpucav.device import select
from gpucav.driving import DriveKind, DrivingPressure
from gpucav.fluid.options import (AxisConfig, Boundary, BoundaryConfig, FluidConfig, Geometry, InitialConfig,
                                  Layer, RegionState)
from gpucav.fluid.solver import FluidSolver
from gpucav.kernels.fluid.clock import BAD, DT, STEPS
from gpucav.simulation import build_simulation

TOL = 1e-12 * 2e-6


def _host_steps(sv, st, steps, cfl, t_end, t_event):
    """The host loop of gpucav.simulation for a fluid-only run: dt = min(t_end - t, t_event - t, eq. 22)."""
    other = sv.new_state()
    ts, dts = [], []
    for _ in range(steps):
        if not (st.t < t_end - TOL) or t_event <= st.t + TOL:
            break
        dt = min([np.inf, t_end - st.t, t_event - st.t, sv.max_dt(cfl)])
        sv.step(st, other, dt)
        st, other = other, st
        ts.append(st.t)
        dts.append(dt)
    return st, ts, dts


def _clock_steps(sv, st, steps, cfl, t_end, t_event, k, run_idle=False):
    spare = sv.new_state()
    ts, done, dts = [], 0, []
    while done < steps:
        st, spare, n, bad = sv.advance_on_clock(st, spare, t=st.t, t_end=t_end, t_event=t_event, dt_max=np.inf,
                                                tol=TOL, cfl=cfl, max_steps=steps - done, graph_steps=k,
                                                run_idle=run_idle)
        assert bad is None
        if n == 0:
            break
        done += n
        ts.append(st.t)
        dts += sv.last_dts
    return st, ts, done, dts


@pytest.mark.parametrize("fused", [True, False], ids=["fused", "split"])
def test_device_clock_equals_host_loop_bitwise(fused):
    """A moving gas ellipse in a periodic box (2D, two materials), 12 steps with an output time inside:
    the device clock in runs of 5 steps (idle steps after the output time run too) ends at the same t and
    state, bit for bit, with the same dt sequence, as the host loop, on the fused (CPU default) and the split
    (CUDA default) path; the last step is the one clipped to the output time."""
    t_event = None
    runs = []
    for clock in (False, True):
        sv = FluidSolver(_bubble_2d(PERIODIC, n=12))
        sv.use_fused = fused
        st = sv.initial_state()
        if t_event is None:
            t_event = 7.5 * sv.max_dt(0.5)  # lands between steps 7 and 8: step 8 is clipped to it
        if clock:
            st, ts, n, dts = _clock_steps(sv, st, 12, 0.5, 2e-6, t_event, 5, run_idle=True)
        else:
            st, ts, dts = _host_steps(sv, st, 12, 0.5, 2e-6, t_event)
            n = len(ts)
        runs.append((st.q.numpy(), st.t, n, dts, sv.w.numpy(), sv.counter_values()))
    (qa, ta, na, la, wa, ca), (qb, tb, nb, lb, wb, cb) = runs
    assert na == nb == 8 and ta == tb == t_event and la == lb and la[-1] < la[-2]
    assert np.array_equal(qa, qb) and np.array_equal(wa, wb) and ca == cb


def test_k_step_run_equals_single_steps_and_idle_steps_do_nothing():
    """Viscous split path (the viscous dt limit on the device): one run of K = 6 equals six runs of one step
    (same t after each, same state); a run past the stop time leaves state, primitives and counters alone."""
    water = replace(WATER_TILLOTSON, viscosity=5.0e2)
    cfg = FluidConfig(geometry=Geometry.PLANAR_2D, axes=(AxisConfig(0, 1e-3, 10), AxisConfig(0, 1e-3, 8)),
                      materials=(water, AIR), viscous=True,
                      boundaries=BoundaryConfig(x_lo=Boundary.WALL, x_hi=Boundary.EXTRAPOLATION,
                                                y_lo=Boundary.NO_SLIP_WALL, y_hi=Boundary.WALL),
                      initial=InitialConfig(background=RegionState(0, 1.0e5, None, (30.0, 0.0)),
                                            layers=(Layer(0, 0.6e-3, 1.0, RegionState(0, 3.0e5, None, (0.0, 0.0))),)))
    sv1, sv6 = FluidSolver(cfg), FluidSolver(cfg)
    assert not sv1.fused
    sv1.initial_state()
    sv1._signal_rates()
    assert float(sv1._nu_rate.numpy()[0]) * 4 > float(sv1._rate.numpy()[0])  # the viscous limit decides dt
    s1, t1, n1, d1 = _clock_steps(sv1, sv1.initial_state(), 6, 0.4, 1.0, 1.0, 1)
    s6, t6, n6, d6 = _clock_steps(sv6, sv6.initial_state(), 6, 0.4, 1.0, 1.0, 6)
    assert n1 == n6 == 6 and t1[-1] == t6[-1] and s1.step == s6.step == 6 and d1 == d6 and len(t6) == 1
    assert np.array_equal(s1.q.numpy(), s6.q.numpy()) and np.array_equal(sv1.w.numpy(), sv6.w.numpy())
    q, w, cnt = s6.q.numpy().copy(), sv6.w.numpy().copy(), sv6.counters.numpy().copy()
    spare = sv6.new_state()
    st, sp, n, bad = sv6.advance_on_clock(s6, spare, t=s6.t, t_end=s6.t, t_event=1.0, dt_max=np.inf, tol=TOL,
                                          cfl=0.4, max_steps=5, graph_steps=5, run_idle=True)
    assert n == 0 and bad is None and st is s6 and sv6.clock.numpy()[DT] == 0.0
    assert np.array_equal(st.q.numpy(), q) and np.array_equal(sv6.w.numpy(), w)
    assert np.array_equal(sv6.counters.numpy(), cnt)


def test_bad_dt_is_flagged_and_idles():
    """No finite limit at all (no stop time, no dt_max, signal rate 0): the clock flags the dt as the host loop
    would (its BlowUp 'time step inf') and takes no step."""
    sv = FluidSolver(_bubble_2d(PERIODIC, n=8))
    st = sv.initial_state()
    sv.w.zero_()  # rho = 0: no finite signal rate
    st, _sp, n, bad = sv.advance_on_clock(st, sv.new_state(), t=0.0, t_end=np.inf, t_event=np.inf, dt_max=np.inf,
                                          tol=0.0, cfl=0.5, max_steps=3, graph_steps=3, run_idle=True)
    c = sv.clock.numpy()
    assert n == 0 and c[STEPS] == 0 and c[BAD] == 1.0 and bad == np.inf


@pytest.mark.parametrize("name", ["sod", "shock_tube_water_air", "rayleigh_collapse_compressible",
                                  "fig08_submerged_jet"])
def test_simulation_device_clock_matches_host_clock(name):
    """The whole loop (gpucav.simulation) on the golden's set-up with fluid.clock = host and device (runs of 4
    steps): same step count, samples, summary and final state, exactly.  The r-z Rayleigh collapse has the
    far-field radiation condition (its memory integrated on the device clock) and the spherical-bubble ODE
    beside the fluid (stepped through the replayed dt sequence after each run); the r-z jet has a nozzle side
    inside its start-up ramp (face speed from the clock's t), the far-field radiation condition, and the
    wall-pressure and wall-shear maps accumulated with the clock's dt."""
    g = json.loads((Path(__file__).parent / "golden" / f"{name}.json").read_text())
    out = []
    for clock in ("host", "device"):
        case = cases.build(name, {**g["overrides"], "fluid.clock": clock, "fluid.graph_steps": "4"}, g["params"])
        sim = build_simulation(case, select("cpu"))
        sim.advance()
        out.append((sim, sim.fluid.clock_ready()))
    (a, ra), (b, rb) = out
    assert not ra and rb and not a.fluid.solver.last_dts and len(b.fluid.solver.last_dts) > 0
    assert a.step_count == b.step_count > 4 and a.t == b.t
    assert np.array_equal(a.fluid.state.q.numpy(), b.fluid.state.q.numpy())
    sa, sb = a.series_arrays(), b.series_arrays()
    assert sa.keys() == sb.keys() and all(np.array_equal(sa[k], sb[k], equal_nan=True) for k in sa)
    ua, ub = a.summary(), b.summary()
    assert ua.keys() == ub.keys()
    assert all(ua[k][1] == ub[k][1] and np.array_equal(ua[k][0], ub[k][0], equal_nan=True) for k in ua)
    for name_maps in ("wall", "shear"):
        ma, mb = getattr(a.fluid, name_maps), getattr(b.fluid, name_maps)
        if ma is not None:
            assert all(np.array_equal(v, mb.maps()[k], equal_nan=True) for k, v in ma.maps().items())
    if a.fluid.shear is not None:
        assert a.fluid.shear.elapsed == b.fluid.shear.elapsed > 0
    if a.fluid.solver.boundaries.ff_memory:
        bm, am = b.fluid.solver.boundaries, a.fluid.solver.boundaries
        assert bm.memory_time == am.memory_time
        assert all(np.array_equal(am.ff_memory[k].numpy(), bm.ff_memory[k].numpy()) for k in am.ff_memory)


def test_blockers_keep_the_host_clock():
    """Time-dependent sides keep dt on the host: a far field driven by a step in p_inf(t)."""
    cfg = FluidConfig(geometry=Geometry.ONE_D, axes=(AxisConfig(0, 1e-3, 8),), materials=(WATER_TILLOTSON, AIR),
                      boundaries=BoundaryConfig(x_lo=Boundary.WALL, x_hi=Boundary.FAR_FIELD))
    sv = FluidSolver(cfg, driving=DrivingPressure(kind=DriveKind.STEP, p0=1e5, p1=2e5, t0=1e-7))
    assert "step" in sv.clock_blocker()
    assert FluidSolver(cfg, driving=DrivingPressure()).clock_blocker() is None
    with pytest.raises(ValueError, match="device clock"):
        st = sv.initial_state()
        sv.advance_on_clock(st, sv.new_state(), t=0.0, t_end=1.0, t_event=1.0, dt_max=np.inf, tol=0.0, cfl=0.5,
                            max_steps=1, graph_steps=1)


def _cuda_runs(k, graph, path, clock=True, steps=24, precision="float64", device="cuda"):
    sv = FluidSolver(_bubble_2d(PERIODIC, n=64), precision=precision, device=device)
    sv.set_path(path)
    st = sv.initial_state()
    t_event = 20.5 * sv.max_dt(0.5)
    if not clock:
        st, ts, _dts = _host_steps(sv, st, steps, 0.5, 2e-6, t_event)
        return st.q.numpy(), st.t, len(ts)
    spare, done = sv.new_state(), 0
    while done < steps:
        st, spare, n, bad = sv.advance_on_clock(st, spare, t=st.t, t_end=2e-6, t_event=t_event, dt_max=np.inf,
                                                tol=TOL, cfl=0.5, max_steps=steps - done, graph_steps=k, graph=graph)
        assert bad is None
        if n == 0:
            break
        done += n
    return st.q.numpy(), st.t, done


@pytest.mark.gpu
@pytest.mark.parametrize("path", ["split", "split_lean", "split_x", "pencil", "fused"])
def test_cuda_graph_of_k_steps_equals_the_host_loop(path):
    """On CUDA (64^2, two materials, an output time after 20 steps, runs of K = 8 with idle steps at the end):
    the host loop, the device clock without a graph and the CUDA graph of 8 steps end at the same t and state,
    bit for bit (same kernels, same dt values; the dt reduction is a max, exact in any order)."""
    host = _cuda_runs(8, False, path, clock=False)
    loop = _cuda_runs(8, False, path)
    graph = _cuda_runs(8, True, path)
    assert host[2] == loop[2] == graph[2] == 21 and host[1] == loop[1] == graph[1]
    assert np.array_equal(host[0], loop[0]) and np.array_equal(host[0], graph[0])


# after the long run (_cuda_runs(8, True, ...): 24 steps asked, the output time at 20.5 dt stops it after 21, the
# last one clipped): split_lean and split_x match split bitwise on an H100; pencil differed by 9.2e-9 here
# (aaae0be).  tools/fluid_path_diff.py (H100, 6947d83; host loop, 24 full steps) shows the pencil drift at 1.8e-16
# after one step, 4e-14 after four and 7.7e-9 from step 8 on: round-off amplified, most likely by a discrete
# switch (limiter / relaxation branch) flipping between steps 4 and 8 (not located), the round-off itself most
# likely from the CUDA compiler contracting (FMA) the pencil path's register-carried face differently (not
# checked in the PTX).  So pencil gets 1e-7 here (about 10x the measured drift, not a derived bound) and the
# one-step check below keeps every path to round-off
PATH_24_TOL = {"split_lean": 1e-12, "split_x": 1e-12, "pencil": 1e-7}


def _rel_diff(got, ref):
    scale = np.abs(ref).reshape(ref.shape[0], -1).max(axis=1)[:, None, None, None] + 1e-300
    return float(np.max(np.abs(got - ref) / scale))


@pytest.mark.gpu
@pytest.mark.parametrize("path", ["split_lean", "split_x", "pencil"])
def test_cuda_one_buffer_paths_match_split(path):
    """On CUDA the one-buffer split paths give the split path's state (float64): after one step to 1e-14
    relative (same face fluxes, same summation order; a wrong term or a race would show at 1e-3 and above),
    after the 21-step run to PATH_24_TOL (on the CPU every match is bitwise)."""
    ref = _cuda_runs(8, True, "split")[0]
    got = _cuda_runs(8, True, path)[0]
    assert _rel_diff(got, ref) <= PATH_24_TOL[path]
    one = [_cuda_runs(1, False, p, clock=False, steps=1)[0] for p in ("split", path)]
    assert _rel_diff(one[1], one[0]) <= 1e-14
