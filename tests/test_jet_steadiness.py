"""The 'jet' report's steadiness check (gpucav/fluid/jetstats.py, issue 13): the averaging window split in two
halves by the fluid module (gpucav/fluid/adapter.py), a wall-jet station settled when u_m of the halves agree
to SETTLED_TOL, and the exponents fitted over the settled stations only.

Synthetic mean fields on fig08's r-z grid (4 cells per D, +-10 D, so that 3-7 D lie >= 2 D inside the side):
u_r = U(r) f(n) with U = 0.6 V0 (r / 2D)^-1.1 and one wall-normal shape f for every r, fed to
FluidModule.sample at 13 times over [average_after, t_end]; no fluid step runs (a few seconds).
"""
from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from gpucav import cases
from gpucav.device import select
from gpucav.fluid.adapter import FluidModule
from gpucav.fluid.jetstats import SETTLED_TOL, jet_report, station_settled

NEW_KEYS = ("mean_u_t0", "mean_u_split", "mean_u_halves_known", "mean_u_half2_count", "mean_u_half2_sum")


def _case(**sets):
    return cases.build("fig08_submerged_jet", sets, {"cells_per_d": "4", "half_width": "10"})


def _field(module, gain_from: float | None, gain: float) -> np.ndarray:
    """u (2, 1, nz, nr): u_r = U(r) f(n), u_z = 0; times ``gain`` at r >= gain_from D."""
    g = module.solver.grid
    D = 2.0 * module.cfg.boundaries.inflow_radius
    V0 = abs(module.cfg.boundaries.inflow_speed)
    r, z = g.centers(0), g.centers(1)
    n = g.faces[1][-1] - z  # distance from the wall (y_hi)
    U = 0.6 * V0 * (np.maximum(r, D) / (2.0 * D)) ** -1.1
    if gain_from is not None:
        U = np.where(r >= gain_from * D, gain * U, U)
    delta = 0.5 * D
    f = (n / delta) * np.exp(1.0 - n / delta)
    u = np.zeros((2, 1, len(z), len(r)))
    u[0, 0] = f[:, None] * U[None, :]
    return u


def _sampled(case, gain_from=None, gain=1.2):
    """A module fed 13 samples over [average_after, t_end): 7 before the split, the last 6 (second half) with
    the field times ``gain`` at r >= ``gain_from`` D."""
    m = FluidModule(case, select("cpu"))
    after, t_end = case.fluid.probes.average_after, case.time.t_end
    h = (t_end - after) / 12.5  # split = after + 6.25 h: no sample near it
    real = m.primitives()
    base, moved = _field(m, None, 1.0), _field(m, gain_from, gain)
    for j in range(13):
        m._prim = dict(real, u=(moved if j >= 7 else base))
        m.sample(after + j * h)
    m._prim = None
    return m


def _fit(rep, ks):
    k = np.array(ks, float)
    return float(np.polyfit(np.log(k), np.log([rep[f"wall_jet_um_r{i}D"][0] for i in ks]), 1)[0])


def test_station_settled_rule():
    """5 % of u_m and both halves above 0.05 V0: the rule itself, on numbers."""
    assert station_settled(0.30, 0.31, 0.305, 1.0) == pytest.approx((0.01 / 0.305, True))
    assert station_settled(0.30, 0.36, 0.33, 1.0)[1] is False  # 18 % apart
    assert station_settled(0.01, 0.0101, 0.01, 1.0)[1] is False  # steady, but no wall jet there (< 0.05 V0)
    rel, ok = station_settled(math.nan, math.nan, 0.3, 1.0)
    assert math.isnan(rel) and not ok


def test_unsettled_outer_stations_leave_the_fit():
    """Halves 20 % apart at r >= 5.5 D (6, 7 D): those stations unsettled and out of the fit, which is then the
    fit over 3-5 D; the same field with equal halves fits 3-7 D at about the field's -1.1."""
    case = _case()
    m = _sampled(case, gain_from=5.5, gain=1.2)
    assert (m.mean_count, m.mean_count2, m.mean_halves_known) == (13, 6, True)
    rep = jet_report(m)
    assert rep["jet_mean_samples_half2"][0] == 6 and rep["jet_mean_halves_known"][0] == 1
    expect = 0.2 / ((7 + 6 * 1.2) / 13)  # (1.2 - 1) / the whole window's mean factor
    for k in range(2, 10):
        change = rep[f"wall_jet_um_half_change_r{k}D"][0]
        assert change == pytest.approx(expect if k >= 6 else 0.0, rel=1e-12, abs=1e-12), k
    assert rep["wall_jet_settled_count"][0] == 4  # 2, 3, 4, 5 D
    assert rep["wall_jet_fit_count"][0] == 3
    assert rep["wall_jet_um_exponent"][0] == pytest.approx(_fit(rep, [3, 4, 5]), rel=1e-12)
    assert abs(rep["wall_jet_nhalf_exponent"][0]) < 1e-9  # one shape f for every r: n_half the same

    steady = jet_report(_sampled(case))
    assert steady["wall_jet_settled_count"][0] == 8 and steady["wall_jet_fit_count"][0] == 5
    a = steady["wall_jet_um_exponent"][0]
    assert a == pytest.approx(_fit(steady, [3, 4, 5, 6, 7]), rel=1e-12)
    # the stations are the cell centres nearest to k D, at k D + D/8: the fit in k reads U(r) ~ r^-1.1 as ~-1.07
    assert abs(a + 1.1) < 0.05
    assert abs(a - rep["wall_jet_um_exponent"][0]) > 1e-6  # the outer stations did count there


def test_too_few_settled_stations_give_nan(caplog):
    """Unsettled from 4.5 D on: only 3 and 4 D are settled inside 3-7 D, the exponents are NaN and the log says why."""
    m = _sampled(_case(), gain_from=4.5, gain=1.2)
    with caplog.at_level(logging.WARNING, logger="gpucav.fluid.jetstats"):
        rep = jet_report(m)
    assert rep["wall_jet_fit_count"][0] == 2
    assert math.isnan(rep["wall_jet_um_exponent"][0]) and math.isnan(rep["wall_jet_nhalf_exponent"][0])
    assert "not fitted" in caplog.text and "r / D = 5, 6, 7" in caplog.text


def test_halves_through_checkpoints():
    """The split survives a checkpoint; one from before the split existed loads with the halves unknown (NaN
    changes and exponents); a t_end moved after the second half began makes them unknown too."""
    case = _case()
    m = _sampled(case, gain_from=5.5, gain=1.2)
    d = m.state_dict()
    assert all(k in d for k in NEW_KEYS)
    want = jet_report(m)

    again = FluidModule(case, select("cpu"))
    again.load_state_dict(d)
    got = jet_report(again)
    assert got.keys() == want.keys()
    assert all(got[k][0] == want[k][0] or (math.isnan(got[k][0]) and math.isnan(want[k][0])) for k in want)

    old = FluidModule(case, select("cpu"))
    old.load_state_dict({k: v for k, v in d.items() if k not in NEW_KEYS})
    rep = jet_report(old)
    assert rep["jet_mean_halves_known"][0] == 0 and rep["jet_mean_samples"][0] == 13
    assert rep["wall_jet_um_r3D"][0] == want["wall_jet_um_r3D"][0]  # the whole window's mean as before
    assert math.isnan(rep["wall_jet_um_half_change_r3D"][0]) and rep["wall_jet_settled_count"][0] == 0
    assert math.isnan(rep["wall_jet_um_exponent"][0])

    # restarts at the old t_end (24 D/V0, the window began at 12) under a longer t_end: to 28.8 D/V0 the new split
    # is 20.4 D/V0, inside what was sampled: unknown; to 48 D/V0 it is 30 D/V0, after every sample so far: all of
    # them are the new first half, and the halves stay known
    d_end = dict(d, t=np.array(case.time.t_end))
    moved = FluidModule(_case(**{"time.t_end": repr(1.2 * case.time.t_end)}), select("cpu"))
    moved.load_state_dict(d_end)
    assert moved.mean_halves_known is False and math.isnan(jet_report(moved)["wall_jet_um_half_change_r3D"][0])
    later = FluidModule(_case(**{"time.t_end": repr(2.0 * case.time.t_end)}), select("cpu"))
    later.load_state_dict(d_end)
    assert later.mean_halves_known is True and later.mean_count2 == 0 and later.mean_u2 is None
    assert later.mean_split_time() > case.time.t_end


def test_jet_plots_draw_with_the_steadiness_title(tmp_path):
    """jet_plots (the fig09 panel's title names the settled stations and the fit) runs on a split window and on
    one with too few settled stations; the goldens run with plots off, so nothing else draws it (~1 s, Agg)."""
    from gpucav.fluid.jetstats import jet_plots

    for sub, gain_from in (("fit", 5.5), ("nan", 4.5)):
        out = tmp_path / sub
        out.mkdir()
        files = jet_plots(_sampled(_case(), gain_from=gain_from, gain=1.2), out, {})
        names = {p.name for p in files}
        assert "fig09_wall_jet_profiles.png" in names, names
        assert all(p.is_file() and p.stat().st_size > 1000 for p in files)
