"""gpucav bench nuclei (issue 11, Performance) at a tiny size: it completes on a physically sane coupled set-up.

The bench used to blow up (CPU n = 32 with 20000 nuclei, i.e. the 10^7-on-256^3 density of 4.8 nuclei per cell: NaN
radii at step 5): it stepped at half the fluid's CFL step and ignored nuclei.max_dt (the coupled limit was 7.2e-10 s
against its dt of 2.1e-9 s), seeded nuclei up to one cell in radius (void fraction 0.37..0.8 deposited at t = 0),
and its 5-step window (10 ns) held none of the nuclei's collapses (~1 us away).  Here n = 12 with 1100 nuclei in the
central 6^3 cells: the same 5.1 nuclei per cell, so the coupled limit is the one that sets dt."""
from __future__ import annotations

import math

from gpucav.benches import nuclei as bench


def test_bench_nuclei_tiny_dense_runs_sane():
    r = bench.run_bench("cpu", nuclei=[1100], n=12, steps=3)
    (row,) = r["rows"]
    for key in ("fluid_step_s", "coupled_step_s", "fluid_with_sources_s", "nuclei_part_s", "nuclei_steps_per_s"):
        assert math.isfinite(row[key]) and row[key] > 0, key
    assert math.isfinite(row["extra_fluid_steps"])
    assert math.isfinite(r["isolated_median_collapse_s"]) and r["isolated_median_collapse_s"] > 0
    # the timed window lies over the collapses: the bar, >= 1 % of the nuclei collapsing in it (measured
    # here: ~20 %); a collapse is a minimum of R, so it cannot exceed the fraction with any minimum in the window
    assert row["collapse_target_met"] and row["collapsed_fraction"] >= 0.01
    assert row["collapsed_fraction"] <= row["minimum_fraction"] <= 1.0
    assert math.isfinite(row["collapse_R_max_over_R_min"]) and row["collapse_R_max_over_R_min"] > 1.0
    # the step the run loop would take, min(fluid CFL, nuclei.max_dt): at this density the coupled limit sets it at
    # every window step (the old bench stepped at ~3x it)
    assert row["dt_set_by_nuclei"] == 1.0 and row["dt_s"][1] <= row["nuclei_limit_s"][1]
    # dilute and sub-grid: the deposited void fraction stays far below alpha_max = 0.5 (the old set-up: 0.37..0.8
    # at t = 0); 0.05 is a sanity bound, not a fit (measured ~2e-3)
    assert 0.0 < row["void_fraction_max"] < 0.05
    assert row["cap_hits"] == 0 and row["substeps_mean"] >= 1.0
