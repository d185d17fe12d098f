"""The fluid summary's collapse keys all mean "after the gas volume's peak" (gpucav/fluid/adapter.py, review-s12
M3-M5): a bubble has collapsed only when its volume fell by COLLAPSE_DROP_FRACTION (5 %) of the run's volume
range below its peak (a plateau or one noisy last sample is no collapse minimum); t_peak_wall_center /
peak_wall_center_pressure are the largest wall-centre pressure after the volume peak (not the release wave), the
jet-impact threshold is a quarter of that peak, and t_min_volume_over_bubble_t_min is t_min_volume over the
spherical model's first collapse minimum (a growing model's t = 0 is none).  Made-up series, exact values;
FluidModule.summary runs on a stand-in module (no solver: < 1 s)."""
from __future__ import annotations

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest

from gpucav.fluid.adapter import FluidModule
from gpucav.fluid.collapse import COLLAPSE_DROP_FRACTION, collapse_minimum

P_FAR = 101325.0  # the far-field pressure without a driving (gpucav.fluid.boundaries.p_inf(None, t))
R0 = 1.0e-5


def _summary(series: dict, gas: bool = True) -> dict:
    """FluidModule.summary on a stand-in module: a 3D bubble (cfg.dim 3, bubble R0) with a wall, no counters,
    events, shear, hand-off or report."""
    mod = NS(solver=NS(counter_values=lambda: {}), events=None, gas=[0] if gas else [],
             wall=NS(maps=lambda: {"peak": np.array([1.0e6])}), _eps=float(np.finfo(np.float64).eps),
             cfg=NS(dim=3, report=NS(value="none")), case=NS(bubble=NS(R0=R0), driving=None),
             state=NS(t=float(series["t"][-1])), handoff_report=None, shear=None, pfield=None,
             _track_wall_max=False)
    return {k: v[0] for k, v in FluidModule.summary(mod, {k: np.asarray(v, float) for k, v in series.items()}).items()}


def _grow_collapse() -> dict:
    """Grows 1 -> 8 (peak at index 3), collapses to 1.2 at index 7 (above its initial 1), rebounds.  The wall
    centre sees the release wave at index 1 (4 MPa) and the collapse's impact at index 7 (0.8 MPa: below a
    quarter of the release peak, above 2 p_far); the model's radius peaks at index 3 and has its first minimum
    at index 6."""
    t = np.arange(10) * 1.0e-6
    v = np.array([1.0, 3.0, 6.0, 8.0, 7.0, 5.0, 2.0, 1.2, 1.5, 2.0]) * 1e-15  # global minimum: t = 0
    pw = np.array([1.0, 40.0, 2.0, 1.0, 1.0, 1.0, 1.5, 8.0, 1.5, 1.0]) * 1e5
    r = np.array([1.0, 1.5, 1.8, 2.0, 1.9, 1.5, 0.9, 1.2, 1.5, 1.7]) * R0
    return {"t": t, "fluid_gas_volume": v, "fluid_R_eq": np.cbrt(3 * v / (4 * math.pi)), "R": r,
            "fluid_p_wall_center": pw}


def test_a_plateau_or_a_noisy_last_sample_is_no_collapse_minimum():
    assert COLLAPSE_DROP_FRACTION == 0.05
    # range 7 (1 .. 8): 5 % of it is 0.35 below the peak
    assert collapse_minimum([1.0, 4.0, 8.0, 8.0, 7.99, 7.995]) is None  # a plateau (the old rule: index 4)
    assert collapse_minimum([1.0, 4.0, 8.0, 7.98]) is None  # one sample a little below the peak
    assert collapse_minimum([1.0, 8.0, 7.66]) is None  # fell 0.34 < 0.35
    assert collapse_minimum([1.0, 8.0, 7.64]) == 2  # fell 0.36: a collapse in progress, its minimum so far
    assert collapse_minimum([1.0, 4.0, 8.0, 7.0, 3.0, 5.0]) == 4
    # a collapse from the start falls by its whole range, however short the run (the CI-sized goldens)
    assert collapse_minimum([8.0, 7.999, 7.998]) == 2
    assert collapse_minimum([1.0, 2.0, 3.0, 3.5]) is None and collapse_minimum([math.nan, 3.0]) == 1


def test_the_wall_centre_peak_is_the_collapse_peak_after_the_volume_maximum():
    s, t = _summary(_grow_collapse()), _grow_collapse()["t"]
    assert s["t_min_volume"] == t[7]
    # the collapse's peak at index 7, not the release wave's 4 MPa at index 1
    assert (s["t_peak_wall_center"], s["peak_wall_center_pressure"]) == (t[7], 8.0e5)
    assert s["peak_wall_pressure"] == 1.0e6  # the wall map's peak of the whole run, release included


def test_the_jet_threshold_is_a_quarter_of_the_collapse_peak():
    s, t = _summary(_grow_collapse()), _grow_collapse()["t"]
    # threshold max(2 p_far, 0.25 x 0.8 MPa) = 0.2026 MPa: the impact counts (0.25 x the release peak did not)
    assert (s.get("t_jet_impact"), s.get("wall_center_peak_count")) == (t[7], 1.0)


def test_the_time_ratio_is_t_min_volume_over_the_models_first_collapse_minimum():
    s, t = _summary(_grow_collapse()), _grow_collapse()["t"]
    # the model's first minimum is index 6 (its t = 0 is no minimum: it grows first); the fluid's is index 7
    assert s["t_min_volume_over_bubble_t_min"] == pytest.approx(t[7] / t[6], rel=1e-15)
    # window: up to the model's minimum, R >= 0.5 R0 (all of 0..6); the largest |R_eq / R - 1| there
    ser = _grow_collapse()
    err = np.abs(ser["fluid_R_eq"][:7] / ser["R"][:7] - 1.0)
    assert s["R_eq_vs_bubble_max_rel_error"] == pytest.approx(float(err.max()), rel=1e-15)


def test_a_bubble_ending_on_a_plateau_has_no_collapse_keys():
    ser = _grow_collapse()
    ser["fluid_gas_volume"] = np.array([1.0, 3.0, 6.0, 7.6, 7.9, 8.0, 7.99, 8.0, 7.995, 7.99]) * 1e-15
    ser["fluid_R_eq"] = np.cbrt(3 * ser["fluid_gas_volume"] / (4 * math.pi))
    s = _summary(ser)
    for key in ("t_min_volume", "R_eq_min", "t_peak_wall_center", "peak_wall_center_pressure", "t_jet_impact",
                "wall_center_peak_count", "t_min_volume_over_bubble_t_min"):
        assert key not in s, key
    assert s["peak_wall_pressure"] == 1.0e6


def test_without_gas_the_wall_centre_peak_is_the_whole_run():
    s = _summary({k: v for k, v in _grow_collapse().items() if k in ("t", "fluid_p_wall_center")}, gas=False)
    assert (s["t_peak_wall_center"], s["peak_wall_center_pressure"]) == (1.0e-6, 4.0e6)
    # threshold max(2 p_far, 0.25 x 4 MPa) = 1 MPa: the 4 MPa local maximum at index 1 is the one impact
    assert (s["t_jet_impact"], s["wall_center_peak_count"]) == (1.0e-6, 1.0)


def test_a_handoff_nan_prefix_is_skipped_and_a_collapse_from_it_keeps_the_whole_fluid_phase():
    # the fluid phase starts at index 3 (a BEM hand-off just before jet impact): volume and pressure NaN before;
    # the bubble collapses from its first fluid sample, so the window is the whole fluid phase
    nan = math.nan
    t = np.arange(8) * 1.0e-6
    v = np.array([nan, nan, nan, 5.0, 3.0, 1.0, 2.0, 2.5]) * 1e-15
    pw = np.array([nan, nan, nan, 3.0, 2.0, 9.0, 4.0, 1.0]) * 1e5
    s = _summary({"t": t, "fluid_gas_volume": v, "fluid_R_eq": np.cbrt(3 * v / (4 * math.pi)),
                  "fluid_p_wall_center": pw})
    assert s["t_min_volume"] == t[5] and s["R_eq_min"] == pytest.approx(np.cbrt(3e-15 / (4 * math.pi)), rel=1e-15)
    assert (s["t_peak_wall_center"], s["peak_wall_center_pressure"]) == (t[5], 9.0e5)
    assert (s["t_jet_impact"], s["wall_center_peak_count"]) == (t[5], 1.0)
    assert "t_min_volume_over_bubble_t_min" not in s  # no spherical model in the series


def test_a_constant_volume_splits_nothing_and_a_nonfinite_volume_is_ignored():
    ser = _grow_collapse()
    ser["fluid_gas_volume"] = np.full(10, 4.0e-15)  # a gas that keeps its volume (sod): no minimum worth a time
    ser["fluid_R_eq"] = np.cbrt(3 * ser["fluid_gas_volume"] / (4 * math.pi))
    s = _summary({k: ser[k] for k in ("t", "fluid_gas_volume", "fluid_R_eq", "fluid_p_wall_center")})
    assert "t_min_volume" not in s and "R_eq_min" not in s
    assert (s["t_peak_wall_center"], s["peak_wall_center_pressure"]) == (1.0e-6, 4.0e6)  # the whole run
    # an infinite sample is no volume: the range (and the 5 % rule) comes from the finite ones
    assert collapse_minimum([1.0, 8.0, -math.inf, 7.0]) == 3
    assert collapse_minimum([math.nan]) is None and collapse_minimum([math.nan, 2.0, math.nan]) == 1


def test_a_model_that_only_grows_has_no_collapse_minimum_and_no_time_ratio():
    ser = _grow_collapse()
    ser["R"] = np.linspace(1.0, 2.0, 10) * R0  # the model still grows at the end: its window is the whole run
    s = _summary(ser)
    assert "t_min_volume_over_bubble_t_min" not in s and s["t_min_volume"] == ser["t"][7]
    err = np.abs(ser["fluid_R_eq"] / ser["R"] - 1.0)
    assert s["R_eq_vs_bubble_max_rel_error"] == pytest.approx(float(err.max()), rel=1e-15)
    assert s["R_eq_vs_bubble_window_R_min_over_R0"] == pytest.approx(1.0, rel=1e-15)
