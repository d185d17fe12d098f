"""The fluid summary's collapse minimum and jet-impact window (gpucav/fluid/adapter.py): for a bubble that first
grows (Fig. 18's release at 1 MPa, a pressure-drop bubble) the volume minimum worth a time comes after the volume
peak, not at t = 0, and a bubble still growing at the end has none; the wall-pressure peaks before the volume
peak (the release wave) are no jet impact.  Exact index checks on made-up series."""
from __future__ import annotations

import math

import numpy as np

from gpucav.fluid.collapse import collapse_minimum, growth_peak


def test_a_bubble_that_grows_then_collapses_has_its_minimum_after_the_peak():
    # grows 1 -> 8, collapses to 3 (above the initial 1), rebounds to 5: the minimum is the collapse (index 4)
    v = [1.0, 4.0, 8.0, 6.0, 3.0, 5.0, 4.0]
    assert growth_peak(v) == 2
    assert collapse_minimum(v) == 4


def test_a_collapse_from_the_start_keeps_the_global_minimum():
    v = [8.0, 6.0, 2.0, 0.5, 1.5, 1.0]
    assert collapse_minimum(v) == int(np.argmin(v)) == 3


def test_a_bubble_still_growing_at_the_end_has_no_minimum():
    assert collapse_minimum([1.0, 2.0, 3.0, 3.5]) is None
    assert growth_peak([1.0, 2.0, 3.0, 3.5]) == 3


def test_nan_samples_before_a_handoff_are_skipped():
    nan = math.nan
    v = [nan, nan, 5.0, 4.0, 1.0, 2.0]  # the fluid phase starts at index 2 (a BEM hand-off)
    assert growth_peak(v) == 2
    assert collapse_minimum(v) == 4
    assert collapse_minimum([nan, nan, 3.0]) == 2  # one finite sample is its own minimum
    assert growth_peak([nan, nan]) is None and collapse_minimum([nan]) is None
